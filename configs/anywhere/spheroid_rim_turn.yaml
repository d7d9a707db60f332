# The paper's spheroid standing on its rim like a wheel (its axis, body z, horizontal along y),
# rolled through a full turn: the contact goes once round its equator, through two points that
# are the poles of its first chart.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace: {bounds: {x: [-0.25, 1.2], y: [-0.4, 0.4]}}
start: {orientation: [0.7071068, 0, 0, 0.7071068], contact: [0.0, 0.0]}        # body -y down
goal: {orientation: [0.7071068, 0, 0, 0.7071068], contact: [0.9424778, 0.0]}   # 2π × 0.15 further
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {seed: 1}
