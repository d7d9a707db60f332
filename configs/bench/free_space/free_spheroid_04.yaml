# Free-space pair 4 (benchmarks/make_free_space_tasks.py): 0.34 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2246509, 0.8128526, -0.5186725, 0.1406463], contact: [0.3511, -0.2407]}
goal: {orientation: [0.3760972, -0.4463559, -0.0762484, 0.8083957], contact: [0.5858, -0.4890]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 5}
