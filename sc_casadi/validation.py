"""Small input checks shared by the model descriptions (never ``assert``)."""

import math
import numbers

from .errors import ModelError

__all__ = ["check_positive", "check_finite", "check_count", "check_name"]


def check_finite(value, what, error=ModelError):
    """Return ``value`` as float, or raise ``error`` naming ``what`` if not a finite number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{what} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise error(f"{what} must be finite, got {value!r}")
    return float(value)


def check_positive(value, what, error=ModelError):
    value = check_finite(value, what, error)
    if value <= 0.0:
        raise error(f"{what} must be > 0, got {value!r}")
    return value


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
