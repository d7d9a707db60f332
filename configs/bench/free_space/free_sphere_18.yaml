# Free-space pair 18 (benchmarks/make_free_space_tasks.py): 0.41 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2583134, 0.6045832, -0.7522381, 0.0434877], contact: [-0.0579, -0.0057]}
goal: {orientation: [-0.0360193, 0.3678481, 0.3445301, 0.8629539], contact: [0.2105, 0.3081]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 19}
