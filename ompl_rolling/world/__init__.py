"""The rolling object's surroundings: obstacle specs, and the world that answers
distance, collision and motion-certification queries (FCL, trimesh)."""

from .collision import Certification, PlaneBounds, World
from .obstacles import Box, Cylinder, HalfSpace, Mesh, Obstacle

__all__ = ["Box", "Certification", "Cylinder", "HalfSpace", "Mesh", "Obstacle", "PlaneBounds", "World"]
