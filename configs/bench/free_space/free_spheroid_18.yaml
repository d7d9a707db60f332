# Free-space pair 18 (benchmarks/make_free_space_tasks.py): 0.51 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.4204752, -0.4946072, -0.6462404, 0.4011704], contact: [0.2074, -0.0234]}
goal: {orientation: [-0.4073937, -0.1881897, -0.2712667, 0.8514866], contact: [-0.1737, 0.3149]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 19}
