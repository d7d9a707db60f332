# Size too small: a sphere of a tenth of a micrometre.
object: {shape: sphere, radius: 1.0e-7}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
