# Free-space pair 15 (benchmarks/make_free_space_tasks.py): 0.29 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [0.3491917, 0.6568154, -0.6546418, 0.1345469], contact: [0.3183, -0.2690]}
goal: {orientation: [0.2592223, -0.823219, -0.2808828, 0.4197847], contact: [0.1484, -0.5009]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 16}
