# A user's egg (configs/egg.py) given as an atlas of three charts, so that the contact may go
# over its ends: lying along x between two walls 11 cm apart, tumbled end over end to the same
# pose one meridian (35.3 cm) further. It is longer (14 cm) than the gap: it cannot roll sideways.
# With the one chart of egg.egg its ends are out of reach: no motion is found (10 s, 0 m rolled).
object: {shape: parametric, module: egg.py, function: egg_atlas,
         parameters: {radius: 0.04, half_length: 0.07, asymmetry: 0.2}}
workspace:
  bounds: {x: [-0.15, 0.55], y: [-0.2, 0.2]}
  obstacles:
    - {type: box, center: [0.2, 0.08, 0.1], size: [0.8, 0.05, 0.2], name: left wall}
    - {type: box, center: [0.2, -0.08, 0.1], size: [0.8, 0.05, 0.2], name: right wall}
start: {orientation: [0, 0.7071068, 0, 0.7071068], contact: [0.0, 0.0]}          # body +x down
goal: {orientation: [0, 0.7071068, 0, 0.7071068], contact: [0.35294124, 0.0]}    # a meridian further
tolerance: {position: 1.0e-3, orientation: 1.0e-3}
planner: {seed: 1}
