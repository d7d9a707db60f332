# A triaxial ellipsoid (24 × 18 × 12 cm) turned from resting on its shortest axis onto its
# middle one (another face), past two boxes.
object: {shape: ellipsoid, semi_axes: [0.12, 0.09, 0.06]}
workspace:
  bounds: {x: [-0.4, 0.9], y: [-0.4, 0.6]}
  obstacles:
    - {type: box, center: [0.3, 0.3, 0.2], size: [0.15, 0.15, 0.4], name: tall box}
    - {type: box, center: [0.25, -0.2, 0.05], size: [0.2, 0.2, 0.1], name: low box}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0.7071068, 0, 0, 0.7071068], contact: [0.6, 0.1]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {global: RRTstar, time: 30.0, seed: 3}
