# A ball rolled in a straight line for 2πr, one full revolution: its contact runs round a great
# circle of the ball, through both poles of its first chart (the development goes on in another).
object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-0.2, 0.85], y: [-0.3, 0.3]}}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.6283185, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {seed: 1}
