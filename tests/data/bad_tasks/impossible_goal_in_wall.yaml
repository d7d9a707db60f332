# Impossible: the goal is inside the wall beyond y = 0.5 (a half-space named "north wall").
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: halfspace, normal: [0, 1, 0], offset: 0.5, name: north wall}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.0, 0.45]}
