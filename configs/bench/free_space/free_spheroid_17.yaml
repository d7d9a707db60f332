# Free-space pair 17 (benchmarks/make_free_space_tasks.py): 0.23 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2348945, -0.0878715, 0.4186095, 0.8728512], contact: [-0.2285, -0.1971]}
goal: {orientation: [-0.1972687, -0.7476271, -0.6223465, 0.1217526], contact: [-0.4462, -0.2674]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 18}
