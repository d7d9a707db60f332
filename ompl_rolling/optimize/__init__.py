"""Short exact rolling motions by optimization.

- :mod:`.connection`: the shortest exact connection between two states found by a
  direct optimizer over the plane path (scipy's SLSQP), certified among obstacles.
- :mod:`.shortcut`: an anytime improver of a whole plan by such connections.
"""

from .connection import Connection, ConnectionOptions, certified_roll, shortest_connection
from .shortcut import PlanShortener, ShortcutOptions

__all__ = ["Connection", "ConnectionOptions", "PlanShortener", "ShortcutOptions", "certified_roll",
           "shortest_connection"]
