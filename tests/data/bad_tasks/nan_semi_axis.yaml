# Not a finite number: a semi-axis of .nan.
object: {shape: ellipsoid, semi_axes: [0.15, .nan, 0.10]}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
