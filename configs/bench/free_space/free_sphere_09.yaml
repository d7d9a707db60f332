# Free-space pair 9 (benchmarks/make_free_space_tasks.py): 0.25 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.3294091, -0.3103826, -0.7309714, 0.5107182], contact: [0.1246, -0.1295]}
goal: {orientation: [0.9648788, -0.0483891, 0.2579457, 0.0114607], contact: [0.2477, 0.0897]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 10}
