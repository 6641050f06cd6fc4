"""Plain-text formatting shared by the analysis kinds' summary lines (numbers, tables,
matrices); the command line prints what they produce."""

import math

__all__ = ["number", "table", "matrix"]


def number(value, digits=6):
    """``value`` with ``digits`` significant digits, or ``n/a`` for None and non-finite."""
    if value is None:
        return "n/a"
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    return f"{value:.{digits}g}"


def table(rows, indent="     "):
    """Lines of ``rows`` (tuples of str): the first column left-aligned, the others right."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for r in rows:
        cells = [r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
        lines.append(indent + "  ".join(cells).rstrip())
    return lines


def matrix(m, indent="       "):
    """Lines of the nested list ``m`` in brackets, 5 significant digits (``n/a`` if empty)."""
    if not m:
        return [indent + "n/a"]
    rows = [[number(v, 5) for v in row] for row in m]
    width = max(len(c) for r in rows for c in r)
    return [indent + "[" + "  ".join(c.rjust(width) for c in r) + "]" for r in rows]

