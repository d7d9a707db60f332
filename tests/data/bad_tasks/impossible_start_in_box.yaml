# Impossible: the start pose overlaps the box named "crate".
object: {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
  obstacles:
    - {type: box, center: [0.15, 0.0, 0.1], size: [0.2, 0.2, 0.2], name: crate}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0, 1], contact: [0.6, 0.0]}
