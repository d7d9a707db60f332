# Free-space pair 13 (benchmarks/make_free_space_tasks.py): 0.38 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.5187128, -0.1648772, -0.8192161, 0.1806586], contact: [-0.2531, 0.2066]}
goal: {orientation: [0.2309851, 0.193251, 0.9076616, 0.292319], contact: [0.1006, 0.3321]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 14}
