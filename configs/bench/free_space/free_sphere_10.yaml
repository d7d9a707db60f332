# Free-space pair 10 (benchmarks/make_free_space_tasks.py): 0.25 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.3151082, -0.7649737, 0.3134846, 0.4661003], contact: [-0.1160, -0.1451]}
goal: {orientation: [0.5493854, 0.3808747, 0.7351935, 0.1122529], contact: [-0.0197, -0.3727]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 11}
