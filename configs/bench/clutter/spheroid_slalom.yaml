# The paper's spheroid (30 × 30 × 20 cm) under a ceiling 25 cm high, slaloming between two
# pillars to a goal 1.35 m away, turned by 180°. Under the ceiling the contact normal stays
# within 42° of the short axis, so the object advances by loops near its pole only.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.65], y: [-0.45, 0.45]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25, name: ceiling}
    - {type: cylinder, center: [0.45, 0.12, 0.5], radius: 0.06, height: 1.0, name: first pillar}
    - {type: cylinder, center: [0.9, -0.12, 0.5], radius: 0.06, height: 1.0, name: second pillar}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 1, 0], contact: [1.35, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 60.0, seed: 1}
