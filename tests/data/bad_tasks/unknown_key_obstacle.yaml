# Unknown key in an obstacle: a cylinder given a box's size.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: box, center: [0.5, 0.5, 0.1], size: [0.2, 0.2, 0.2]}
    - {type: cylinder, center: [-0.5, 0.5, 0.1], radius: 0.05, height: 0.2, size: [0.1, 0.1, 0.2]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
