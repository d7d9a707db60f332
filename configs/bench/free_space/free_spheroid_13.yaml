# Free-space pair 13 (benchmarks/make_free_space_tasks.py): 0.28 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.1273288, 0.2229888, 0.8676471, 0.4257368], contact: [0.0124, 0.1833]}
goal: {orientation: [0.6815579, 0.0421191, -0.3855175, 0.6205489], contact: [0.0361, 0.4604]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 14}
