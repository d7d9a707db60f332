# A triaxial ellipsoid (24 × 18 × 12 cm) along an L-shaped lane, 50 cm wide then 36 cm wide
# after a left turn, from resting on its shortest axis to resting on its middle one.
object: {shape: ellipsoid, semi_axes: [0.12, 0.09, 0.06]}
workspace:
  bounds: {x: [-0.3, 1.0], y: [-0.25, 1.0]}
  obstacles:
    - {type: box, center: [0.35, -0.35, 0.15], size: [1.5, 0.2, 0.3], name: outer wall}
    - {type: box, center: [1.08, 0.4, 0.15], size: [0.2, 1.5, 0.3], name: end wall}
    - {type: box, center: [0.11, 0.7, 0.15], size: [1.0, 0.9, 0.3], name: inner block}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0.7071068, 0, 0, 0.7071068], contact: [0.8, 0.85]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTConnect, time: 60.0, seed: 1}
