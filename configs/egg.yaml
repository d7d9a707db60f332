# A user's object in a task file: an egg (configs/egg.py), rolled from lying on one side to lying
# on the other, turned by 90° and moved 0.5 m, between two boxes. Loading this task runs egg.py.
object: {shape: parametric, module: egg.py, function: egg,
         parameters: {radius: 0.09, half_length: 0.12, asymmetry: 0.2}}
workspace:
  bounds: {x: [-0.2, 0.7], y: [-0.4, 0.4]}
  obstacles:
    - {type: box, center: [0.25, 0.26, 0.1], size: [0.12, 0.12, 0.2], name: left box}
    - {type: box, center: [0.3, -0.27, 0.15], size: [0.14, 0.12, 0.3], yaw: 0.4, name: right box}
start: {orientation: {axis: [0, 1, 0], angle: 1.5707963}, contact: [0.0, 0.0]}   # body +x down
goal: {orientation: [0.5, -0.5, 0.5, 0.5], contact: [0.5, 0.0]}                   # body -x down, turned 90°
planner: {global: RRTConnect, time: 30.0, seed: 1}
