# A ball (radius 10 cm) across a floor cluttered with twelve boxes, turned over on the way.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}
  obstacles:
    - {type: box, center: [-0.45, -0.55, 0.15], size: [0.25, 0.2, 0.3], yaw: 0.3}
    - {type: box, center: [-0.05, -0.7, 0.15], size: [0.2, 0.3, 0.3], yaw: -0.2}
    - {type: box, center: [0.45, -0.5, 0.15], size: [0.3, 0.2, 0.3], yaw: 0.6}
    - {type: box, center: [-0.7, -0.05, 0.15], size: [0.2, 0.25, 0.3], yaw: 0.1}
    - {type: box, center: [-0.25, -0.15, 0.15], size: [0.25, 0.25, 0.3], yaw: 0.8}
    - {type: box, center: [0.2, -0.05, 0.15], size: [0.2, 0.3, 0.3], yaw: -0.5}
    - {type: box, center: [0.7, 0.05, 0.15], size: [0.25, 0.2, 0.3], yaw: 0.2}
    - {type: box, center: [-0.5, 0.4, 0.15], size: [0.3, 0.2, 0.3], yaw: -0.3}
    - {type: box, center: [0.0, 0.35, 0.15], size: [0.2, 0.2, 0.3], yaw: 0.4}
    - {type: box, center: [0.45, 0.45, 0.15], size: [0.25, 0.25, 0.3], yaw: 0.0}
    - {type: box, center: [-0.2, 0.75, 0.15], size: [0.3, 0.2, 0.3], yaw: 0.7}
    - {type: box, center: [0.25, 0.8, 0.15], size: [0.2, 0.25, 0.3], yaw: -0.6}
start: {orientation: [0, 0, 0, 1], contact: [-0.8, -0.8]}
goal: {orientation: [0.5, 0.5, 0.5, 0.5], contact: [0.8, 0.8]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 60.0, seed: 1}
