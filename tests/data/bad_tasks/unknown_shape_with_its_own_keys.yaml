# Unknown shape given with keys of its own: the message should name the shape, the root cause.
object: {shape: cube, size: 0.2}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
