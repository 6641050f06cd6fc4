"""Rendering many figures to PNG bytes, in parallel worker processes where the platform forks
cheaply (rendering, not solving, dominates a small scenario's run time)."""

import os
import sys

from .mechanism import figure_png

__all__ = ["render_pngs"]

_MAKERS = []  # the figure makers being rendered; forked workers inherit them


def _render(index):
    """PNG bytes of maker ``index`` (or None if it has nothing to draw), and a problem."""
    try:
        fig = _MAKERS[index]()
        return (None if fig is None else figure_png(fig)), ""
    except Exception as exc:  # noqa: BLE001 - one bad plot must not lose the others
        return None, f"{type(exc).__name__}: {exc}"


def render_pngs(makers):
    """``(png bytes or None, problem)`` per zero-argument figure maker, in order.

    A maker returning None has nothing to draw; one that raises gives its exception as the
    problem (one line) and the others are still rendered.
    """
    global _MAKERS
    _MAKERS = list(makers)
    try:
        workers = min(len(_MAKERS), os.cpu_count() or 1)
        if workers > 1 and sys.platform.startswith("linux"):
            import multiprocessing

            try:
                with multiprocessing.get_context("fork").Pool(workers) as pool:
                    return pool.map(_render, range(len(_MAKERS)))
            except OSError:  # no processes to be had: draw them here
                pass
        return [_render(i) for i in range(len(_MAKERS))]
    finally:
        _MAKERS = []
