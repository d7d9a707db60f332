# Free-space pair 15 (benchmarks/make_free_space_tasks.py): 0.45 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.7522231, 0.4446194, 0.2475292, 0.4185729], contact: [0.2804, 0.3837]}
goal: {orientation: [-0.4272789, 0.4423025, 0.651886, 0.4436731], contact: [0.3524, -0.0619]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 16}
