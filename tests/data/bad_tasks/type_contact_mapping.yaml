# Wrong type: the contact as a mapping {x, y} instead of a list [x, y].
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: {x: 0.0, y: 0.0}}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
