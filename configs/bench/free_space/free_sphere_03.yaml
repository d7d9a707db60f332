# Free-space pair 3 (benchmarks/make_free_space_tasks.py): 0.33 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.1141998, -0.3508264, -0.4613443, 0.8068709], contact: [0.3204, -0.1445]}
goal: {orientation: [-0.236558, -0.2866547, -0.8696442, 0.3249436], contact: [0.4287, 0.1624]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 4}
