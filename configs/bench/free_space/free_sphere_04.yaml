# Free-space pair 4 (benchmarks/make_free_space_tasks.py): 0.40 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.5442264, 0.4367871, -0.6543599, 0.2912863], contact: [0.0972, -0.1023]}
goal: {orientation: [-0.0160287, -0.2150163, 0.2101278, 0.9536023], contact: [0.4461, -0.2936]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 5}
