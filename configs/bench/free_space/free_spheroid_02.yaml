# Free-space pair 2 (benchmarks/make_free_space_tasks.py): 0.24 m apart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}
start: {orientation: [-0.4328518, -0.8024814, 0.0459059, 0.4081123], contact: [0.2725, 0.1884]}
goal: {orientation: [-0.7676578, -0.1207831, -0.5685385, 0.2699573], contact: [0.4866, 0.0777]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 4.0, seed: 3}
