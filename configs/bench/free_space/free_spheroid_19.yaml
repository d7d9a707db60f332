# Free-space pair 19 (benchmarks/make_free_space_tasks.py): 0.23 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.8230671, 0.0058123, -0.5656086, 0.0511243], contact: [0.1223, -0.2803]}
goal: {orientation: [-0.54041, 0.1847601, 0.5869061, 0.5739007], contact: [0.0204, -0.0757]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 20}
