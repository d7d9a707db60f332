# Free-space pair 6 (benchmarks/make_free_space_tasks.py): 0.30 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.0526621, -0.4343668, 0.6091578, 0.6614219], contact: [-0.0311, 0.2946]}
goal: {orientation: [-0.0777806, -0.8360229, 0.5341373, 0.0985558], contact: [0.1567, 0.5230]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 7}
