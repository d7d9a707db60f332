# Missing required field: no start.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
