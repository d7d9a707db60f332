# The paper's spheroid standing on its rim on the point (0.15, 0, 0), a pole of its first chart
# (body +x down), rolled to lie flat (body -z down) turned by 90° and 0.4 m away, past a box: the
# task is planned in a chart of its atlas that has both contacts inside.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 0.8], y: [-0.5, 0.5]}
  obstacles:
    - {type: box, center: [0.22, 0.3, 0.1], size: [0.12, 0.2, 0.2], name: box}
start: {orientation: {axis: [0, 1, 0], angle: 1.5707963}, contact: [0.0, 0.0]}   # body +x down
goal: {orientation: {axis: [0, 0, 1], angle: 1.5707963}, contact: [0.4, 0.1]}     # body -z down
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {seed: 1, time: 40.0}
