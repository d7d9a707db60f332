# Impossible: a triaxial ellipsoid resting on an end of its longest (x) axis, a pole of its chart.
object: {shape: ellipsoid, semi_axes: [0.12, 0.09, 0.06]}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, -0.7071068, 0, 0.7071068], contact: [0.3, 0.0]}
