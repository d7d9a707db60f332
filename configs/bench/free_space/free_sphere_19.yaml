# Free-space pair 19 (benchmarks/make_free_space_tasks.py): 0.47 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.5418947, -0.3722617, 0.1877778, 0.7297334], contact: [-0.0100, -0.1050]}
goal: {orientation: [0.5256866, 0.8239835, 0.1428527, 0.155878], contact: [0.1224, -0.5575]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 20}
