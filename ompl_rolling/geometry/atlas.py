"""Several charts of one surface, and a contact state carried from one to another.

A first part of an atlas: the transition itself. A state ``(u, x, ψ)`` is a chart point and
the angle ψ of that chart's Gauss frame in the plane (``R x_o = (cos ψ, −sin ψ, 0)``, see
:mod:`ompl_rolling.kinematics.pose`). In another chart of the same surface the contact is the
same body point, so ``u'`` is its coordinates there; both Gauss frames have the same outward
normal, so the new ``x_o'`` is the old one turned in the tangent plane by
``δ = atan2(y_o · x_o', x_o · x_o')``, and

    R x_o' = cos δ R x_o + sin δ R y_o = (cos(ψ + δ), −sin(ψ + δ), 0):   ψ' = ψ + δ.

The pose, and so every physical quantity, is unchanged (tested: the poses of both states
agree, and rolling a path before or after the transition ends in the same pose).
"""

from __future__ import annotations

import numpy as np

from .surface import Surface


def transition(source: Surface, target: Surface, u, psi) -> tuple[np.ndarray, np.ndarray]:
    """The state(s) ``(u, ψ)`` of chart ``source`` in chart ``target`` of the same surface:
    ``(u', ψ')``, u (..., 2), ψ (...). ``target`` must invert its chart
    (``chart_coordinates``, as the ellipsoid's charts do); raises
    :class:`~ompl_rolling.errors.ChartDomainError` where the contact is outside its domain."""
    u = np.asarray(u, dtype=float)
    u_target = target.chart_coordinates(source.point(u))
    frame, frame_target = source.frame(u), target.frame(u_target)
    x_new = frame_target[..., :, 0]
    delta = np.arctan2(np.sum(frame[..., :, 1] * x_new, axis=-1), np.sum(frame[..., :, 0] * x_new, axis=-1))
    return u_target, np.asarray(psi, dtype=float) + delta
