# Free-space pair 5 (benchmarks/make_free_space_tasks.py): 0.60 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.456598, 0.4408102, 0.6515126, 0.4156151], contact: [-0.0000, -0.3252]}
goal: {orientation: [-0.6843259, 0.3139485, -0.1360474, 0.6439142], contact: [-0.4923, 0.0106]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 6}
