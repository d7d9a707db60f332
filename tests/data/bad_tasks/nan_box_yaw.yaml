# Not a finite number: a box's yaw of NaN.
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: box, center: [0.5, 0.5, 0.1], size: [0.2, 0.2, 0.2], yaw: .NaN}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.3, 0.0]}
