"""Each analysis kind's options: what a file may leave out of an analysis, and the options
the kind runs with (:attr:`Analysis.options <sc_casadi.scenario.build.Analysis>`).

One function per kind (:data:`OPTIONS`), each the one place its kind's options are
completed; every default is the schema's (:func:`~sc_casadi.scenario.schema.default`), and
a key the kind's function does not fill is the analysis function's own default (``None``).
The builder calls the kind's function by name, and the kind's class
(:mod:`sc_casadi.scenario.analyses`) holds the same function as its ``options``. It is a
light module of its own, not the kind's: the builder runs for ``sc-casadi validate``, which
imports no solver and no analysis machinery.

Examples
--------
>>> equilibrium_options({"load_factor": 2}, "analyses[0].equilibrium", None)
{'initial': None, 'load_steps': None, 'load_factor': 2.0}
>>> buckling_options({"path": {"max_factor": 3}}, "analyses[0].buckling", None)["path"]
{'max_factor': 3.0, 'num': 50}
"""

from dataclasses import dataclass

import numpy as np

from .schema import default

__all__ = ["References", "OPTIONS", "complete_options", "equilibrium_options",
           "stiffness_options", "buckling_options", "sweep_options", "perturbation_options"]


@dataclass(frozen=True)
class References:
    """What the options of an analysis may name, and how a name is checked.

    Attributes
    ----------
    point_names : list of str
        The model's points, in file order.
    frames : list of str
        The model's frames.
    loads : list
        The file's ``loads`` items (as written).
    check : callable
        ``check(name, path)``: True if ``name`` is one point or frame, else an error is
        noted at the key path ``path`` (:func:`~sc_casadi.scenario.build.point_or_frame`).
    check_moving : callable
        ``check_moving(name, path, why)``: True if the point or frame ``name`` moves, else
        an error is noted at ``path`` saying it is fixed to the ground, ``why`` what it
        cannot give there, and which points and frames move
        (:func:`~sc_casadi.scenario.build.ground_names`).
    """

    point_names: list
    frames: list
    loads: list
    check: object
    check_moving: object


def perturbation_options(kind, pert):
    """The ``perturbation`` of a ``kind`` analysis with its defaults: ``mode`` and
    ``amplitude``."""
    pert = pert or {}
    pdef = f"analyses[].{kind}.perturbation."
    return {"mode": int(pert.get("mode", default(pdef + "mode"))),
            "amplitude": float(pert.get("amplitude", default(pdef + "amplitude")))}


def equilibrium_options(opts, path, refs, kind="equilibrium"):
    """An equilibrium's options: ``load_factor`` (the schema's default), ``initial`` and
    ``load_steps`` (None: from rest, adaptive steps)."""
    return {"initial": opts.get("initial"), "load_steps": opts.get("load_steps"),
            "load_factor": float(opts.get("load_factor",
                                          default(f"analyses[].{kind}.load_factor")))}


def stiffness_options(opts, path, refs):
    """A stiffness analysis's: an equilibrium's, and ``at`` (None: the chain's last frame),
    which must be one point or frame."""
    full = equilibrium_options(opts, path, refs, kind="stiffness")
    at = opts.get("at")
    if at is not None and refs.check(at, path + ("at",)):
        refs.check_moving(at, path + ("at",), "its stiffness is not defined (no load "
                          "displaces it: the answer would be a zero matrix)")
    full["at"] = at
    return full


def buckling_options(opts, path, refs):
    """A buckling analysis's: ``max_factor`` and ``count`` (None: the search's own), and
    ``path`` (None: no path) with its ``num``."""
    spec = opts.get("path")
    return {"max_factor": opts.get("max_factor"), "count": opts.get("count"),
            "path": None if spec is None else {
                "max_factor": float(spec["max_factor"]),
                "num": int(spec.get("num", default("analyses[].buckling.path.num")))}}


def sweep_options(opts, path, refs):
    """A sweep's: ``load_factors`` (``num`` evenly spaced from ``from`` to ``to``),
    ``initial`` (None: from rest) and ``point`` (default: the point of the first force,
    else the last point, else the last frame)."""
    lf = opts["load_factor"]
    num = int(lf.get("num", default("analyses[].sweep.load_factor.num")))
    point = opts.get("point")
    if point is None:
        point = _default_point(refs.loads, refs.point_names, refs.frames)
    else:
        refs.check(point, path + ("point",))
    return {"load_factors": np.linspace(float(lf["from"]), float(lf["to"]), num).tolist(),
            "initial": opts.get("initial"), "point": point}


def _default_point(loads, point_names, frames):
    for item in loads:
        if "force" in item:
            return item["force"]["at"]
    return point_names[-1] if point_names else frames[-1]


#: Analysis kind -> the function completing its options (a kind not listed, ``design``,
#: takes its options as written and checks them itself).
OPTIONS = {"equilibrium": equilibrium_options, "stiffness": stiffness_options,
           "buckling": buckling_options, "sweep": sweep_options}


def complete_options(kind, opts, path, refs):
    """``opts`` of a ``kind`` analysis at key path ``path`` completed by its kind's
    function (:data:`OPTIONS`): the file's keys, then the kind's completed ones over them."""
    full = dict(opts)
    complete = OPTIONS.get(kind)
    if complete is not None:
        full.update(complete(opts, path, refs))
    return full
