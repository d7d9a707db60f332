# Free-space pair 14 (benchmarks/make_free_space_tasks.py): 0.42 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.7953999, 0.0677576, -0.5936892, 0.1013954], contact: [0.1900, 0.1213]}
goal: {orientation: [-0.3596476, 0.6772202, -0.563919, 0.3066298], contact: [0.1192, 0.5306]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 15}
