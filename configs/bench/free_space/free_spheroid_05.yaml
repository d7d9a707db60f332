# Free-space pair 5 (benchmarks/make_free_space_tasks.py): 0.40 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.083601, -0.9899139, 0.1085607, 0.0359995], contact: [-0.1564, 0.1563]}
goal: {orientation: [0.7528066, -0.3905524, 0.0562536, 0.5268648], contact: [0.0883, -0.1661]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 6}
