# Free-space pair 12 (benchmarks/make_free_space_tasks.py): 0.31 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.0904661, -0.3954198, 0.6470063, 0.645633], contact: [-0.3091, -0.1059]}
goal: {orientation: [-0.4439885, 0.023744, -0.154133, 0.8823568], contact: [-0.5562, -0.2878]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 13}
