# Free-space pair 12 (benchmarks/make_free_space_tasks.py): 0.33 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.1591564, -0.9637741, -0.0717068, 0.2016602], contact: [0.1480, -0.0474]}
goal: {orientation: [0.0803797, 0.2640922, 0.8299219, 0.4847928], contact: [0.3952, -0.2633]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 13}
