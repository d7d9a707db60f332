# Free-space pair 2 (benchmarks/make_free_space_tasks.py): 0.44 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.5650955, 0.0803887, -0.5373081, 0.6208903], contact: [-0.0418, -0.1079]}
goal: {orientation: [0.4631039, 0.6318103, -0.4917647, 0.3801552], contact: [-0.1892, -0.5203]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 3}
