# Free-space pair 0 (benchmarks/make_free_space_tasks.py): 0.49 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.4821544, 0.3624752, -0.7382095, 0.3019695], contact: [-0.0078, 0.3220]}
goal: {orientation: [-0.14901, 0.4137421, 0.4542407, 0.7747766], contact: [0.0585, 0.8106]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 1}
