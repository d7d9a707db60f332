# Size not positive: a negative third semi-axis.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, -0.10]}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
