# Free-space pair 1 (benchmarks/make_free_space_tasks.py): 0.53 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2622819, -0.3561576, 0.0847635, 0.8928467], contact: [0.1087, 0.2022]}
goal: {orientation: [0.5567002, -0.7658867, 0.2709358, 0.1734827], contact: [0.6367, 0.2526]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 2}
