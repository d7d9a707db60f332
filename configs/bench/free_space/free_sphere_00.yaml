# Free-space pair 0 (benchmarks/make_free_space_tasks.py): 0.35 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.7727176, -0.3535517, -0.3776449, 0.3678221], contact: [-0.2569, 0.1119]}
goal: {orientation: [-0.2811881, -0.2373265, 0.7564606, 0.5407188], contact: [0.0840, 0.0408]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 1}
