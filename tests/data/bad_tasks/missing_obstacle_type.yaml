# Missing required field: an obstacle without a type.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {center: [0.5, 0.5, 0.1], size: [0.2, 0.2, 0.2]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
