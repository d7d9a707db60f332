# Malformed YAML: a duplicate key inside a nested mapping (the later one would silently win).
object: {shape: sphere, radius: 0.1, radius: 0.2}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
