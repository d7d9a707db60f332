# Missing required field: no workspace.
object: {shape: sphere, radius: 0.1}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
