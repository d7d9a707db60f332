# Free-space pair 16 (benchmarks/make_free_space_tasks.py): 0.23 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.6016764, -0.4310335, 0.2227049, 0.6345063], contact: [0.3221, -0.1459]}
goal: {orientation: [-0.4839265, 0.4652459, -0.5999375, 0.4352429], contact: [0.2890, -0.3759]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 17}
