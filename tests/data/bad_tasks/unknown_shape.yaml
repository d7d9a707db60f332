# Unknown shape: a cone is not one of the surfaces a task can name (sphere, ellipsoid).
object: {shape: cone, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
