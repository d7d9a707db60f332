# Impossible: a chart-state goal whose u1 (0.01) is outside the chart domain 0.02 < u1 < pi - 0.02.
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-1, 1], y: [-1, 1]}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {u: [0.01, 1.0], x: [0.3, 0.0], psi: 0.0}
