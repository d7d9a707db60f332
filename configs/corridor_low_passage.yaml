# The paper's corridor with a low passage: for 20 cm of its length the ceiling is at 22 cm, so
# there the contact normal must stay within about 24° of the short axis (the object is 20 cm tall
# resting flat): the loops have to shrink to pass.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.5], y: [-0.275, 0.275]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}                                 # ceiling at 25 cm
    - {type: halfspace, normal: [0, 1, 0], offset: 0.275}                                # left wall
    - {type: halfspace, normal: [0, -1, 0], offset: 0.275}                               # right wall
    - {type: box, center: [0.5, 0.0, 0.36], size: [0.2, 0.6, 0.28], yaw: 0.0}          # low passage: 22 cm
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.0, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 180.0, seed: 1, local: {mode: tuned, quanta: pair, neighbourhood: 0.12}}
