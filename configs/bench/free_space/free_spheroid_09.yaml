# Free-space pair 9 (benchmarks/make_free_space_tasks.py): 0.20 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.5170338, -0.8522525, -0.049969, 0.0620071], contact: [-0.1417, 0.1992]}
goal: {orientation: [-0.5751629, 0.4200936, -0.3284081, 0.6203686], contact: [0.0585, 0.1679]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 10}
