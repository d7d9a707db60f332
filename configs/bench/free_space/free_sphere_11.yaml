# Free-space pair 11 (benchmarks/make_free_space_tasks.py): 0.54 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.5352867, -0.3977969, 0.7119629, 0.2198514], contact: [-0.2274, 0.1201]}
goal: {orientation: [-0.6890895, -0.2769974, -0.5858531, 0.3243522], contact: [-0.1181, 0.6458]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 12}
