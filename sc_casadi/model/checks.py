"""Small input checks shared by the model descriptions (never ``assert``)."""

import math
import numbers

from ..errors import ModelError

__all__ = ["check_positive", "check_nonnegative", "check_finite", "check_pair",
           "check_components", "check_count", "check_name", "point_or_frame", "MAGNITUDE"]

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


def check_components(value, n, what, message, error=ModelError):
    """``n`` finite numbers (a point, a vector) as a tuple; ``message`` if not ``n`` of them,
    ``what`` names them in the finiteness check."""
    try:
        size = len(value)
    except TypeError:
        size = None
    if size != n:
        raise error(message)
    return tuple(check_finite(v, what, error) for v in value)


def check_pair(value, what, message, error=ModelError):
    """Two finite numbers (a planar point, a vector) as a tuple (:func:`check_components`)."""
    return check_components(value, 2, what, message, error)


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


def point_or_frame(name, points, frames, what):
    """The one rule of every input that takes a point or a frame by name (a
    :class:`~sc_casadi.model.loads.Moment`'s ``frame``, ``tangent_stiffness(at=...)``, a
    design's ``compliance.NAME`` / ``stiffness.NAME``; the scenario layer's
    ``build.point_or_frame`` for its keys): ``"point"`` or ``"frame"`` as ``name`` is one of
    ``points`` or ``frames``, None if neither. A name that is both is refused with a
    :class:`ModelError` naming both and the fix (rename the point): the two readings differ
    (a moment on the frame's body or at the point's section, a stiffness at one or the
    other), so neither is taken silently.

    Examples
    --------
    >>> point_or_frame("tip", {"tip": None}, ("base", "beam"), "stiffness at")
    'point'
    >>> try:
    ...     point_or_frame("beam", {"beam": None}, ("base", "beam"), "moment on 'beam'")
    ... except ModelError as exc:
    ...     print(str(exc)[:60])
    moment on 'beam': 'beam' names both a point and a frame (the
    """
    is_point, is_frame = name in points, name in frames
    if is_point and is_frame:
        raise ModelError(
            f"{what}: {name!r} names both a point and a frame (the point {name!r} and the "
            f"frame {name!r}), so it is ambiguous (the frame's pose or the point's?); rename "
            "the point (point and frame names are separate, but an input that takes either "
            "needs one of them)")
    return "point" if is_point else "frame" if is_frame else None
