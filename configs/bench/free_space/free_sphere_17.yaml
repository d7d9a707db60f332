# Free-space pair 17 (benchmarks/make_free_space_tasks.py): 0.55 m apart.
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.2974989, 0.3565137, 0.8822764, 0.0773348], contact: [-0.3373, -0.2303]}
goal: {orientation: [-0.1428863, -0.2319518, -0.8417263, 0.4661316], contact: [-0.7741, 0.1068]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 18}
