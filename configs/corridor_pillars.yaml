# A wider corridor (90 cm, 25 cm high) with three pillars to weave between.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.6], y: [-0.45, 0.45]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}      # ceiling
    - {type: halfspace, normal: [0, 1, 0], offset: 0.45}      # left wall
    - {type: halfspace, normal: [0, -1, 0], offset: 0.45}     # right wall
    - {type: cylinder, center: [0.35, 0.2, 0.5], radius: 0.05, height: 1.0}
    - {type: cylinder, center: [0.75, -0.2, 0.5], radius: 0.05, height: 1.0}
    - {type: cylinder, center: [1.15, 0.2, 0.5], radius: 0.05, height: 1.0}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.4, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 180.0, seed: 1, local: {mode: tuned, quanta: pair, neighbourhood: 0.16}}
