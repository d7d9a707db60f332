# Wrong type: bounds as a list of two ranges instead of a mapping {x, y}.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: [[-1, 1], [-1, 1]]
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
