# Free-space pair 6 (benchmarks/make_free_space_tasks.py): 0.58 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.4315714, -0.8291165, -0.3368757, 0.1132551], contact: [0.3107, 0.0967]}
goal: {orientation: [-0.3092718, 0.6103369, -0.0841269, 0.7244049], contact: [0.0014, -0.3925]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 7}
