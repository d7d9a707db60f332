# Free-space pair 7 (benchmarks/make_free_space_tasks.py): 0.54 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.5706571, -0.8183918, -0.0596878, 0.0319794], contact: [0.1796, -0.0011]}
goal: {orientation: [-0.6625464, 0.6508184, 0.2125375, 0.3038018], contact: [-0.2774, -0.2970]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 8}
