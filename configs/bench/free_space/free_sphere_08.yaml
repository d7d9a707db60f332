# Free-space pair 8 (benchmarks/make_free_space_tasks.py): 0.25 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.869082, 0.1634387, -0.1071409, 0.4544283], contact: [-0.2134, 0.0795]}
goal: {orientation: [-0.4337551, -0.8109745, -0.0117444, 0.3924779], contact: [-0.3131, 0.3130]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 9}
