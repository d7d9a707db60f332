# Free-space pair 3 (benchmarks/make_free_space_tasks.py): 0.57 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.4286221, -0.1039521, -0.8704467, 0.218631], contact: [-0.2826, -0.1681]}
goal: {orientation: [-0.3140309, -0.4989527, 0.7075103, 0.3896922], contact: [-0.3192, -0.7364]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 4}
