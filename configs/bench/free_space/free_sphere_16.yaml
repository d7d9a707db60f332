# Free-space pair 16 (benchmarks/make_free_space_tasks.py): 0.27 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.2780281, 0.8585016, 0.4220281, 0.0869924], contact: [0.1135, -0.0011]}
goal: {orientation: [-0.3998497, 0.8418874, 0.2874854, 0.2206761], contact: [-0.1109, 0.1511]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 17}
