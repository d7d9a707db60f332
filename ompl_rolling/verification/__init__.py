"""Independent first-principles verification of rolling trajectories.

Nothing here uses surface charts, Gauss frames or the contact equations: only
rigid-body poses ``(R, t)`` (body to world, ``y = R q + t``) and the body's
support function. That independence is the point: these modules test the
contact-equation code of :mod:`ompl_rolling.geometry` and
:mod:`ompl_rolling.kinematics`.

- :mod:`.bodies`: convex bodies given by their support function (closed form for ellipsoids;
  from the chart's point map alone for parametric surfaces).
- :mod:`.rigid_body`: a reference roller integrating ``(R, t)`` directly.
- :mod:`.verifier`: the checks of docs/method.md §6 (with its own SO(3) helpers,
  kept private so that nothing here shares code with the package's pose module).
"""

from .bodies import AtlasBody, ChartBody, ConvexBody, EllipsoidBody, SphereBody, body_of
from .rigid_body import RigidRollResult, nearest_rotation, roll_rigid_body, rolling_angular_velocity
from .verifier import (
    Check,
    ObstacleDistance,
    VerificationInputError,
    VerificationReport,
    slip_residuals,
    verify_trajectory,
)

__all__ = [
    "AtlasBody",
    "ChartBody",
    "Check",
    "ConvexBody",
    "EllipsoidBody",
    "ObstacleDistance",
    "RigidRollResult",
    "SphereBody",
    "VerificationInputError",
    "VerificationReport",
    "body_of",
    "nearest_rotation",
    "roll_rigid_body",
    "rolling_angular_velocity",
    "slip_residuals",
    "verify_trajectory",
]
