# A ball (radius 10 cm) through a maze of walls 30 cm high: round the end of the first
# wall, back round the end of the second, to a goal 1.25 m away with the ball turned over.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-0.25, 1.45], y: [-0.7, 0.7]}
  obstacles:
    - {type: box, center: [0.4, -0.225, 0.15], size: [0.08, 0.95, 0.3], name: first wall}
    - {type: box, center: [0.9, 0.225, 0.15], size: [0.08, 0.95, 0.3], name: second wall}
    - {type: box, center: [1.25, -0.45, 0.15], size: [0.2, 0.2, 0.3], name: post}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0.7071068, 0, 0, 0.7071068], contact: [1.25, 0.1]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 60.0, seed: 1}
