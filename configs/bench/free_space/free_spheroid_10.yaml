# Free-space pair 10 (benchmarks/make_free_space_tasks.py): 0.35 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2409958, 0.6330658, -0.0454174, 0.7342248], contact: [0.3023, -0.2612]}
goal: {orientation: [-0.2682762, -0.5989314, 0.7425827, 0.1337161], contact: [0.0222, -0.0527]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 11}
