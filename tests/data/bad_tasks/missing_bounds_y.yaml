# Missing required field: the bounds have x but no y.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
