"""Exceptions raised by ompl_rolling.

Bad input raises a subclass of :class:`ValueError` whose message names the field
and the value received; numerical failures raise :class:`NumericalFailure`, which
planners catch (and answer by shrinking a step) rather than emit an unverified motion.
"""


class OmplRollingError(Exception):
    """Base class of every exception raised on purpose by this package."""


class InvalidInputError(OmplRollingError, ValueError):
    """An argument or a task field has an unusable value."""

    def __init__(self, field: str, value, reason: str):
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{field}: {reason} (got {value!r})")


class ChartDomainError(InvalidInputError):
    """A surface point lies outside the chart's regular domain."""


class NumericalFailure(OmplRollingError, ArithmeticError):
    """A numerical method did not reach its accuracy (it did not return a wrong answer)."""


class GeodesicNotFound(NumericalFailure):
    """The logarithm map (shooting for the geodesic between two points) failed."""
