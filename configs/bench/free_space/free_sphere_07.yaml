# Free-space pair 7 (benchmarks/make_free_space_tasks.py): 0.56 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.3056689, -0.2450348, 0.810173, 0.4360553], contact: [-0.0068, 0.0811]}
goal: {orientation: [-0.1563223, -0.6809476, 0.5402638, 0.4690296], contact: [0.5050, 0.2989]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 8}
