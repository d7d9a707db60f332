# Free-space pair 14 (benchmarks/make_free_space_tasks.py): 0.58 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.4030836, -0.477175, 0.7568581, 0.192337], contact: [-0.2337, -0.1319]}
goal: {orientation: [-0.3181474, 0.376532, -0.7258534, 0.4797319], contact: [0.2977, 0.1083]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 15}
