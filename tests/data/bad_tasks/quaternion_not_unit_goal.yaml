# A quaternion of length 1.128: normalising it would plan to another orientation than the one meant.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.68, 0.9], contact: [0.3, 0.0]}
