# Bad planner seed: 2**64 does not fit OMPL's 64-bit seed.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
planner: {global: RRTConnect, time: 1.0, seed: 18446744073709551616}
