# Missing required field: a physical goal with an orientation but no contact.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1]}
