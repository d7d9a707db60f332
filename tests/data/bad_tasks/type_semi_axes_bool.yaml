# Wrong type: a boolean among the semi-axes ("on" is true in YAML 1.1).
object: {shape: ellipsoid, semi_axes: [0.15, on, 0.10]}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
