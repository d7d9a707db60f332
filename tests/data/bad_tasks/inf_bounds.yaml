# Not a finite number: an unbounded lower x bound.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-.inf, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
