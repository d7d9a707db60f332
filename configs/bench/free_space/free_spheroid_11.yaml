# Free-space pair 11 (benchmarks/make_free_space_tasks.py): 0.29 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.6018909, 0.2049571, 0.7338707, 0.2390686], contact: [0.1892, 0.1739]}
goal: {orientation: [-0.4212998, 0.2402855, -0.5895603, 0.6459009], contact: [-0.0105, 0.3811]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 12}
