"""Small input checks shared by the model descriptions (never ``assert``)."""

import math
import numbers

from ..errors import ModelError

__all__ = ["check_positive", "check_nonnegative", "check_finite", "check_pair", "check_count",
           "check_name", "MAGNITUDE"]

# The model forms products like EI/L, P L^2/EI and L^3: inputs beyond this magnitude (or
# positive ones below its inverse) overflow or underflow them, so they are refused.
MAGNITUDE = 1e100


def check_finite(value, what, error=ModelError):
    """Return ``value`` as float, or raise ``error`` naming ``what`` if not a finite number
    of a magnitude the model can compute with (at most 1e100)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{what} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise error(f"{what} must be finite, got {value!r}")
    if abs(value) > MAGNITUDE:
        raise error(f"{what} is {value!r}, beyond the {MAGNITUDE:g} the model can compute "
                    "with; rescale the units (e.g. mm, N, or nondimensional)")
    return float(value)


def check_positive(value, what, error=ModelError):
    value = check_finite(value, what, error)
    if value <= 0.0:
        raise error(f"{what} must be > 0, got {value!r}")
    if value < 1.0 / MAGNITUDE:
        raise error(f"{what} is {value!r}, below the {1.0 / MAGNITUDE:g} the model can "
                    "compute with; rescale the units")
    return value


def check_nonnegative(value, what, error=ModelError):
    """A finite value >= 0 (a mass, a spring constant that may be zero)."""
    value = check_finite(value, what, error)
    if value < 0.0:
        raise error(f"{what} must be >= 0, got {value!r}")
    return value


def check_pair(value, what, message, error=ModelError):
    """Two finite numbers (a point, a vector) as a tuple; ``message`` if not two of them,
    ``what`` names them in the finiteness check."""
    try:
        size = len(value)
    except TypeError:
        size = None
    if size != 2:
        raise error(message)
    return tuple(check_finite(v, what, error) for v in value)


def check_count(value, what, lo, hi, error=ModelError):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{what} must be a whole number, got {value!r}")
    if not lo <= value <= hi:
        raise error(f"{what} must be between {lo} and {hi}, got {value}")
    return int(value)


def check_name(value, what, error=ModelError):
    if not isinstance(value, str) or not value.strip():
        raise error(f"{what} must be a non-empty string, got {value!r}")
    return value
