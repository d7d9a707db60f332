"""Exceptions raised by ompl_rolling.

Bad input raises a subclass of :class:`ValueError` whose message names the field
and the value received; numerical failures raise :class:`NumericalFailure`, which
planners catch (and answer by shrinking a step) rather than emit an unverified motion.
"""

import itertools
import reprlib


class _ShortRepr(reprlib.Repr):
    """``repr`` with bounded output: long strings, lists and mappings are elided in the
    middle and nesting is cut (``[...]``), so that even a huge value (a YAML alias bomb,
    10**9 strings) is shown in time and on one short line."""

    def __init__(self):
        super().__init__()
        self.maxlevel = 4  # a task file's sections are 4 deep: [i] → start → contact → numbers
        self.maxstring = 100
        self.maxlist = self.maxtuple = self.maxset = self.maxfrozenset = self.maxdeque = self.maxarray = 8
        self.maxdict = 8
        self.maxlong = 40
        self.maxother = 60

    def repr_dict(self, x, level):  # in the order given (reprlib sorts the keys)
        if not x:
            return "{}"
        if level <= 0:
            return "{...}"
        items = [f"{self.repr1(k, level - 1)}: {self.repr1(v, level - 1)}"
                 for k, v in itertools.islice(x.items(), self.maxdict)]
        return "{" + ", ".join(items) + (", ..." if len(x) > self.maxdict else "") + "}"

    def repr_int(self, x, level):
        try:
            return super().repr_int(x, level)
        except ValueError:  # more digits than int -> str converts (sys.get_int_max_str_digits)
            return f"<an integer of about {int(x.bit_length() * 0.30103) + 1} digits>"

    def repr_ndarray(self, x, level):
        return self.repr1(x.tolist() if x.size <= 1000 else x.ravel()[:self.maxlist + 1].tolist(), level)


_SHORT_REPR = _ShortRepr()

#: Longest value shown by :func:`short_repr` (characters).
MAX_REPR = 160


def short_repr(value) -> str:
    """A bounded, one-line ``repr`` of ``value`` for error messages (at most :data:`MAX_REPR`
    characters; what is left out is replaced by ``...``)."""
    try:
        shown = _SHORT_REPR.repr(value)
    except Exception:  # noqa: BLE001 - a message must not fail on a strange value
        shown = f"<{type(value).__name__} object>"
    shown = " ".join(shown.splitlines())
    if len(shown) > MAX_REPR:
        shown = shown[:MAX_REPR - 10] + " ... " + shown[-5:]
    return shown


class OmplRollingError(Exception):
    """Base class of every exception raised on purpose by this package."""


class InvalidInputError(OmplRollingError, ValueError):
    """An argument or a task field has an unusable value."""

    def __init__(self, field: str, value, reason: str):
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(" ".join(f"{field}: {reason} (got {short_repr(value)})".splitlines()))


class ChartDomainError(InvalidInputError):
    """A surface point lies outside the chart's regular domain."""


class NumericalFailure(OmplRollingError, ArithmeticError):
    """A numerical method did not reach its accuracy (it did not return a wrong answer)."""


class GeodesicNotFound(NumericalFailure):
    """The logarithm map (shooting for the geodesic between two points) failed."""


class InputWarning(UserWarning):
    """Input that was taken after a small correction (a quaternion normalised): the message
    names the field and what was done. The command line prints it as one ``warning:`` line."""
