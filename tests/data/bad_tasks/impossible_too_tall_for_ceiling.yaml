# Impossible: a ball 0.2 m across under a ceiling at 0.15 m, in every orientation.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.15}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
