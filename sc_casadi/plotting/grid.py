"""The figure of a grid study (results.json's ``grid`` table): a heat map per output over
two grid keys, a line per output over one key, nothing for three or more keys (the table
in results.json has every value).

Examples
--------
>>> table = {"keys": ["a", "b"], "values": [[1, 2], [10, 20, 30]], "shape": [2, 3],
...          "columns": ["variant", "converged", "a", "b", "out"],
...          "rows": [["v", True, a, b, a * b] for a in (1, 2) for b in (10, 20, 30)]}
>>> fig = grid_figure(table, "a study")
>>> len(fig.axes)  # the heat map and its colour bar
2
"""

import math

import numpy as np

from .mechanism import new_figure, wrapped_title

__all__ = ["grid_figure", "MAX_PANELS"]

# Outputs drawn, at most (the first ones: an equilibrium's pose, then a stiffness...).
MAX_PANELS = 6


def _numeric(values):
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def grid_figure(table, title, labels=None):
    """The figure of ``table`` (the ``grid`` entry of results.json), or None: not two or one
    numeric keys, or no output column. ``labels``: column -> its axis or colour-bar label
    with its unit (``distal thickness [m]``; the scenario layer names them from the
    format's definition); a column without one is labelled by its key path."""
    labels = labels or {}
    keys, values = table.get("keys") or [], table.get("values") or []
    first = 2 + len(keys)
    outputs = (table.get("columns") or [])[first:][:MAX_PANELS]
    if not outputs or len(keys) not in (1, 2) or not all(_numeric(v) for v in values):
        return None
    rows = table.get("rows") or []
    cols = min(3, len(outputs))
    nrows = math.ceil(len(outputs) / cols)
    fig = new_figure((4.6 * cols, 3.8 * nrows))
    fig.suptitle(wrapped_title(title, 110), fontsize=10)
    for k, name in enumerate(outputs):
        ax = fig.add_subplot(nrows, cols, k + 1)
        data = np.array([np.nan if r[first + k] is None else r[first + k] for r in rows],
                        dtype=float)
        if len(keys) == 2:
            grid = data.reshape(len(values[0]), len(values[1]))
            mesh = ax.pcolormesh(values[1], values[0], grid, shading="nearest",
                                 cmap="viridis")
            bar = fig.colorbar(mesh, ax=ax)
            bar.set_label(labels.get(name, name), fontsize=8)
            bar.ax.yaxis.set_major_formatter("{x:.4g}")  # no offset, no 1e6 on top
            bar.ax.tick_params(labelsize=7)
            ax.set_xlabel(labels.get(keys[1], keys[1]), fontsize=8)
            ax.set_ylabel(labels.get(keys[0], keys[0]), fontsize=8)
        else:
            ax.plot(values[0], data, "o-", ms=3)
            ax.set_xlabel(labels.get(keys[0], keys[0]), fontsize=8)
            ax.set_ylabel(labels.get(name, name), fontsize=8)
            ax.grid(True, alpha=0.3)
        ax.set_title(labels.get(name, name).split(" [")[0], fontsize=8)
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    return fig
