# A ball (radius 10 cm) 1 m through a 32 cm gap in a wall, turned by 2 rad about a tilted axis.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-0.4, 1.4], y: [-0.8, 0.8]}
  obstacles:
    - {type: box, center: [0.5, -0.5, 0.15], size: [0.1, 0.68, 0.3], name: wall below the gap}
    - {type: box, center: [0.5, 0.5, 0.15], size: [0.1, 0.68, 0.3], name: wall above the gap}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0.560987, 0.560987, 0.2804935, 0.54028748], contact: [1.0, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 60.0, seed: 1}
