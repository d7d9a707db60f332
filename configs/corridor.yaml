# The paper's example: an ellipsoid with principal axes 30, 30 and 20 cm in a corridor 55 cm wide
# and 25 cm high. Under the ceiling the contact normal must stay within about 42° of the short axis
# (docs/method.md), so the object can only advance by loops near its pole.
# Start resting flat at one end; goal 1 m down the corridor with the heading turned by 90°.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.5], y: [-0.275, 0.275]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}      # ceiling at 25 cm
    - {type: halfspace, normal: [0, 1, 0], offset: 0.275}     # left wall
    - {type: halfspace, normal: [0, -1, 0], offset: 0.275}    # right wall
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.0, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 120.0, seed: 1, local: {mode: tuned, quanta: pair, neighbourhood: 0.16}}
