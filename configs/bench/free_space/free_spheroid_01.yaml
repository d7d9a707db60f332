# Free-space pair 1 (benchmarks/make_free_space_tasks.py): 0.37 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.8972194, -0.3994874, -0.1028366, 0.157581], contact: [0.3141, 0.3054]}
goal: {orientation: [-0.5020737, -0.2207013, -0.1281563, 0.8263104], contact: [0.6707, 0.4147]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 2}
