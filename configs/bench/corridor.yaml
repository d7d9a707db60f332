# The paper's corridor (configs/corridor.yaml) with the benchmark's time limit: the
# 30 × 30 × 20 cm ellipsoid rolled 1 m down a corridor 55 cm wide and 25 cm high, turned by 90°.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.5], y: [-0.275, 0.275]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25, name: ceiling}
    - {type: halfspace, normal: [0, 1, 0], offset: 0.275, name: left wall}
    - {type: halfspace, normal: [0, -1, 0], offset: 0.275, name: right wall}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.0, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 30.0, seed: 1, local: {neighbourhood: 0.16}}
