# A prolate ellipsoid (an egg, 14 cm long, 8 cm wide) lying along x between two walls 11 cm
# apart, tumbled end over end to the same pose one turn further: it cannot roll sideways (it is
# longer than the gap), and its contact goes over both ends, the poles of its first chart.
object: {shape: ellipsoid, semi_axes: [0.04, 0.04, 0.07]}
workspace:
  bounds: {x: [-0.15, 0.55], y: [-0.2, 0.2]}
  obstacles:
    - {type: box, center: [0.2, 0.08, 0.1], size: [0.8, 0.05, 0.2], name: left wall}
    - {type: box, center: [0.2, -0.08, 0.1], size: [0.8, 0.05, 0.2], name: right wall}
start: {orientation: [0, 0.7071068, 0, 0.7071068], contact: [0.0, 0.0]}         # body +x down
goal: {orientation: [0, 0.7071068, 0, 0.7071068], contact: [0.3520316, 0.0]}    # its meridian further
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {seed: 1}
