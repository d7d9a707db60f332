# Impossible: the goal pose overlaps the (unnamed) second obstacle, a vertical post.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: box, center: [-0.6, -0.6, 0.1], size: [0.2, 0.2, 0.2]}
    - {type: cylinder, center: [0.35, 0.0, 0.5], radius: 0.03, height: 1.0}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
