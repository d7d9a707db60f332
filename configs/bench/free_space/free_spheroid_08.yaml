# Free-space pair 8 (benchmarks/make_free_space_tasks.py): 0.23 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.7245814, 0.6258343, -0.2750297, 0.087589], contact: [-0.3780, -0.0458]}
goal: {orientation: [0.1315079, 0.0718647, -0.0278536, 0.9883144], contact: [-0.3287, -0.2744]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 9}
