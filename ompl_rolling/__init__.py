"""ompl_rolling: motion planning for smooth convex objects rolling on a plane among obstacles.

The geometry core (this release): surfaces and their forms, geodesics, the
contact equations of rolling, state ↔ pose conversions, and a first-principles
verifier of rolled trajectories.
"""

from .errors import (ChartDomainError, GeodesicNotFound, InvalidInputError, NumericalFailure,
                     OmplRollingError)
from .geometry.development import Development, DevelopmentFailed, develop, plane_heading
from .geometry.geodesics import Geodesic, exp_map, log_map, parallel_transport
from .geometry.surface import ChartDomain, Ellipsoid, ParametricSurface, Sphere, Surface, SurfaceForms
from .kinematics.pose import (contact_state, matrix_to_quaternion, pose_to_state, quaternion_to_matrix,
                              resting_translation, rotation_angle, state_to_pose)
from .kinematics.rolling import RolledPath, RollingState, roll_curve, roll_path, roll_polyline
from .kinematics.timing import DEFAULT_EXECUTION_LIMITS, ExecutionLimits, time_samples
from .verification import VerificationReport, body_of, verify_trajectory

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_EXECUTION_LIMITS", "ChartDomain", "ChartDomainError", "Development", "DevelopmentFailed", "Ellipsoid", "ExecutionLimits", "Geodesic",
    "GeodesicNotFound", "InvalidInputError", "NumericalFailure", "OmplRollingError", "ParametricSurface",
    "RolledPath", "RollingState", "Sphere", "Surface", "SurfaceForms", "VerificationReport", "__version__",
    "body_of", "contact_state", "develop", "exp_map", "log_map", "matrix_to_quaternion",
    "parallel_transport", "plane_heading", "pose_to_state", "quaternion_to_matrix", "resting_translation", "roll_curve",
    "roll_path", "roll_polyline", "rotation_angle", "state_to_pose", "time_samples", "verify_trajectory",
]
