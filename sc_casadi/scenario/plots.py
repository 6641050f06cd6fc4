"""The PNG plots of a scenario's results: each entry's figures, as its analysis kind draws them
(:meth:`AnalysisKind.plots`), written beside results.json."""

from pathlib import Path

from ..fileio import atomic_write
from ..plotting.grid import grid_figure
from ..plotting.render import render_pngs
from .analyses import REGISTRY
from .quantities import label

__all__ = ["plot_results", "plot_jobs", "grid_labels", "MAX_VARIANT_PLOTS",
           "GRID_VARIANT_PLOTS"]

# A study of many variants draws the first ones' figures only; a grid draws its first
# variant's and its summary (grid.png): a thousand variants' PNGs would take minutes and
# say less than the heat map.
MAX_VARIANT_PLOTS = 24
GRID_VARIANT_PLOTS = 1


def plot_results(scenario, results, out_dir):
    """Draw the plots of every analysis into ``out_dir``.

    With variants, every variant's analyses are drawn with its own mechanism, into files
    named after the variant (``<variant>-01-equilibrium.png``), for the first
    :data:`MAX_VARIANT_PLOTS` variants; a grid draws its first :data:`GRID_VARIANT_PLOTS`
    and its summary, ``grid.png`` (:func:`~sc_casadi.plotting.grid.grid_figure`). Figures
    are rendered in parallel worker processes where the platform forks cheaply, and each
    file is written atomically.

    Returns
    -------
    files : list of str
        Names of the PNG files written (``01-equilibrium.png``, ...), in analysis order.
    problems : list of str
        One line per plot that could not be drawn (the others are still written).
    """
    out_dir = Path(out_dir)
    if not results.get("variants"):
        jobs = plot_jobs(scenario, results["analyses"], "", scenario.name)
    else:
        by_name = {v.name: v for v in scenario.variants}
        jobs = []
        drawn = GRID_VARIANT_PLOTS if results.get("grid") else MAX_VARIANT_PLOTS
        for vres in results["variants"][:drawn]:
            variant = by_name[vres["name"]]
            jobs += plot_jobs(variant.scenario, vres["analyses"], variant.name + "-",
                              f"{scenario.name} / {variant.name}")
        if results.get("grid"):
            table = results["grid"]
            labels = grid_labels(scenario, results)
            jobs.append(("grid.png", lambda: grid_figure(table, f"{scenario.name}: grid of "
                                                                f"{len(table['rows'])} variants",
                                                         labels)))
    files, problems = [], []
    for (fname, _), (png, problem) in zip(jobs, render_pngs([j[1] for j in jobs])):
        if problem:
            problems.append(f"plot {fname}: {problem}")
        elif png is not None:
            atomic_write(out_dir / fname, png)
            files.append(fname)
    return files, problems


def grid_labels(scenario, results):
    """The grid's columns named and unit-ed from the format's definition
    (:func:`~sc_casadi.scenario.quantities.label`): ``model.chain[2].flexure.thickness``
    -> ``distal thickness [m]``, ``analyses[1].cartesian_stiffness[1][1]`` -> ``pad
    stiffness K_yy [N/m]``."""
    chain = (scenario.data.get("model") or {}).get("chain") or []
    elements = {}
    for i, item in enumerate(chain):
        if isinstance(item, dict) and len(item) == 1:
            (kind, spec), = item.items()
            elements[i] = (spec or {}).get("name") or f"{kind}_{i}"
    points = {i: a.options.get("at") for i, a in enumerate(scenario.analyses)
              if a.kind == "stiffness"}
    spatial = getattr(scenario.chain, "space", "") == "spatial"
    return {c: label(c, scenario.units, elements, points, spatial)
            for c in results["grid"]["columns"][2:]}


def plot_jobs(scenario, entries, prefix, name):
    """``(file name, figure maker)`` for every figure the entries' kinds draw.

    The file is ``<prefix><index>-<kind>.png``; a kind's second and later figures of one
    entry add ``-2``, ``-3``, ... An entry of an unregistered kind is not drawn.
    """
    jobs = []
    for i, entry in enumerate(entries):
        kind = REGISTRY.get(entry["type"])
        if kind is None:
            continue
        makers = kind.plots(scenario, entry, f"{name} [{i + 1}] {kind.name}")
        for j, maker in enumerate(makers):
            suffix = f"-{j + 1}" if j else ""
            jobs.append((f"{prefix}{i + 1:02d}-{kind.name}{suffix}.png", maker))
    return jobs
