# The paper's object and corridor section (55 cm wide, 25 cm high) with a 90° left turn:
# 1 m along x, then up along y. The goal is round the corner, heading along the new leg.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.2], y: [-0.3, 1.2]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}                                  # ceiling
    - {type: box, center: [0.4375, -0.375, 0.5], size: [1.475, 0.2, 1.0], yaw: 0.0}     # outer wall, first leg
    - {type: box, center: [1.275, 0.4625, 0.5], size: [0.2, 1.475, 1.0], yaw: 0.0}      # outer wall, second leg
    - {type: box, center: [0.1625, 0.7375, 0.5], size: [0.925, 0.925, 1.0], yaw: 0.0}   # inner corner block
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [0.9, 0.9]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 180.0, seed: 1, local: {mode: tuned, quanta: pair, neighbourhood: 0.16}}
