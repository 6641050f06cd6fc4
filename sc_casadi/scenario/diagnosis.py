"""Why an answer failed or may be wrong, in words for the summary and results.json: where a
load path stalled, and sections or deflections outside the model's range."""

from ..model.loads import free_pin_moments
from .build import element_paths
from .schema import default

__all__ = ["stall_cause", "file_warnings", "run_warnings", "section_warnings",
           "tolerance_warnings", "strain_warnings", "limited", "free_pin_causes",
           "MIN_SLENDERNESS", "MAX_STRAIN"]


def stall_cause(reached, requested, critical, before=None):
    """Why load stepping stopped at load factor ``reached`` short of ``requested``, given
    the pattern's first critical load factor ``critical`` (None if none): text, or empty
    when nothing points to a cause. ``before``: for a sweep, the first load factor it
    failed at (the path stopped between ``reached``, its last answer, and that).

    >>> print(stall_cause(0.00439, 1.0, 0.0039))
    the load pattern's first critical load factor is 0.0039 (the unloaded mechanism buckles \
there: see a buckling analysis); the loads asked for are 256 times it and the path stalled at \
0.00439 (1.13 times it), where it branches or snaps through: load it below 0.0039 times these \
loads, or give initial, a configuration on the branch you want
    """
    if reached >= requested:
        return ""
    if critical is not None and before is not None and 0 < critical <= before:
        return (f"the load pattern's first critical load factor is {critical:.3g} (the "
                f"unloaded mechanism buckles there: see a buckling analysis), between the "
                f"last load factor answered, {reached:.3g}, and the first that failed, "
                f"{before:.3g}: the path branches or snaps through there; sweep below "
                f"{critical:.3g}, or give initial, a configuration on the branch you want")
    if critical is not None and 0 < critical <= 1.5 * max(reached, 0.0) + 1e-300:
        return (f"the load pattern's first critical load factor is {critical:.3g} (the "
                f"unloaded mechanism buckles there: see a buckling analysis); the loads "
                f"asked for are {requested / critical:.3g} times it and the path stalled at "
                f"{reached:.3g} ({reached / critical:.3g} times it), where it branches or "
                f"snaps through: load it below {critical:.3g} times these loads, or give "
                f"initial, a configuration on the branch you want")
    if before is None and reached == 0:
        # Not a snap-through: the first load step, cut to its smallest, found no equilibrium
        # near rest, where a stiff mechanism always has one.
        return ("the path stalled at its start (load factor 0): even the smallest load step "
                "found no equilibrium near rest, the mark of a degree of freedom with no "
                "stiffness that the loads drive (a free pin, one without a spring, turned by "
                "a moment or torque it cannot carry: no equilibrium exists) or of loads far "
                "beyond the model's range; give such a joint a stiffness or hold the bodies "
                "beyond it, or check the loads' units")
    if critical is not None and 0 < critical < requested:
        return (f"the path stalled at load factor {reached:.3g}, below the pattern's first "
                f"critical load factor {critical:.3g} (buckling of the unloaded mechanism): "
                f"a limit point of the deformed path (snap-through) or a load beyond the "
                f"model's range; a sweep shows the path up to it")
    return (f"the path stalled at load factor {reached:.3g} of {requested:.3g} with no "
            f"critical load of the pattern below the loads asked for: a limit point of "
            f"the deformed path (snap-through) or a load beyond the model's range; a sweep "
            f"shows the path up to it")


def free_pin_causes(scenario, chain=None, loads=None):
    """Why every solve of ``scenario`` (its ``chain`` and ``loads`` unless given: a
    runner's) at a load factor but 0 fails, known before it is tried: each free pin that
    only moments load beyond (:func:`~sc_casadi.model.loads.free_pin_moments`, planar
    models), named by its key path, with the fix. Empty where there is none.

    >>> from sc_casadi.scenario import parse_scenario
    >>> sc = parse_scenario('''
    ... name: p
    ... model: {chain: [{flexure: {length: 0.1, EI: 1.0}}, {pin: {name: p}},
    ...                 {link: {name: l, length: 0.05}}]}
    ... loads: [{moment: {frame: l, value: 0.01}}]
    ... ''')
    >>> print(free_pin_causes(sc)[0])
    model.chain[1].pin (pin 'p') is free (no stiffness) and only moments load the bodies \
beyond it (loads[0].moment, net 0.01 N m): a free pin loaded by a moment has no equilibrium \
(the moment turns it round without end), so every solve at a load factor but 0 fails; give \
the pin a stiffness, or hold the bodies beyond it (a spring, a closure, a contact) or load \
them by a force too
    """
    chain = scenario.chain if chain is None else chain
    loads = scenario.loads if loads is None else loads
    found = free_pin_moments(chain, loads, scenario.contacts or ())
    if not found:
        return []
    paths = element_paths(scenario.data["model"])
    unit = f"{scenario.units.get('force', 'N')} {scenario.units.get('length', 'm')}"
    out = []
    for name, net, moments in found:
        where = _path_text(paths[name][0]) if name in paths else f"pin {name!r}"
        listed = ", ".join(f"loads[{i}].moment" for i in moments)
        out.append(f"{where} (pin {name!r}) is free (no stiffness) and only moments load "
                   f"the bodies beyond it ({listed}, net {net:.6g} {unit}): a free pin loaded "
                   f"by a moment has no equilibrium (the moment turns it round without "
                   f"end), so every solve at a load factor but 0 fails; give the pin a "
                   f"stiffness, or hold the bodies beyond it (a spring, a closure, a "
                   f"contact) or load them by a force too")
    return out


# -- answers outside the model's range -----------------------------------------------------

#: A strip with length / thickness below this is not slender: shear and the section's size,
#: which the Euler-Bernoulli strip ignores, matter (their correction to a cantilever's
#: deflection grows as (thickness / length)^2, some percent here); a unit slip looks like this.
MIN_SLENDERNESS = 5.0
#: A bending strain above this is beyond the small-strain, linear-elastic range the model
#: assumes (and beyond what most flexure materials carry).
MAX_STRAIN = 0.05
#: At most this many warnings are listed (a large grid repeats them); a count follows.
MAX_WARNINGS = 20


def section_warnings(data, where=""):
    """Warnings for the flexures of a scenario's ``data`` (the file's mapping) whose section
    is not slender: thickness (or 2 c) above length / :data:`MIN_SLENDERNESS`, each naming
    its key path -- the mark of a unit slip (``thickness: 0.85`` meaning mm).

    >>> data = {"model": {"chain": [{"flexure": {"name": "d", "length": 0.01,
    ...                                           "thickness": 0.85}}]}}
    >>> print(section_warnings(data)[0])
    model.chain[0].flexure.thickness = 0.85 is 85 times the flexure's length 0.01: not a \
slender strip (length / thickness = 0.0118, the model needs 5 or more); a unit slip (mm \
written in m)?
    """
    out = []
    for path, flex in _flexures(data.get("model") if isinstance(data, dict) else None,
                                ("model",)):
        length = flex.get("length")
        if not _num(length) or length <= 0:
            continue
        for key, factor in (("thickness", 1.0), ("c", 2.0)):
            t = flex.get(key)
            if not _num(t) or t <= 0:
                continue
            thickness = factor * t
            if length / thickness >= MIN_SLENDERNESS:
                continue
            key_path = _path_text(path + ("flexure", key))
            ratio = thickness / length
            size = (f"is {ratio:.3g} times the flexure's length {length:.6g}" if ratio >= 1
                    else f"is {ratio:.3g} of the flexure's length {length:.6g}")
            what = "" if factor == 1.0 else f" (a thickness of {thickness:.6g})"
            out.append(f"{where}{key_path} = {t:.6g}{what} {size}: not a slender strip "
                       f"(length / thickness = {length / thickness:.3g}, the model needs "
                       f"{MIN_SLENDERNESS:g} or more)"
                       + ("; a unit slip (mm written in m)?" if ratio >= 1 else
                          "; shear and the section's size, which the model ignores, "
                          "matter"))
    return out


def tolerance_warnings(data, where=""):
    """Warnings for the flexures of a scenario's ``data`` (the file's mapping, a variant's
    with its overrides applied) that give a ``tolerance`` and a fixed ``n``: the tolerance
    is the target of ``n: auto`` only, so it has no effect there (a variant that sets
    ``n: 3`` over an ``n: auto`` flexure keeps the file's tolerance). Each names its key
    path.

    >>> data = {"model": {"chain": [{"flexure": {"length": 1.0, "EI": 1.0, "n": 3,
    ...                                           "tolerance": 1e-6}}]}}
    >>> print(tolerance_warnings(data)[0])
    model.chain[0].flexure.tolerance = 1e-06 has no effect: the flexure has n = 3, and the \
tolerance is the target of n: auto only (accuracy.tolerance is the estimate's); give n: auto \
to refine to it, or remove the tolerance
    """
    out = []
    for path, flex in _flexures(data.get("model") if isinstance(data, dict) else None,
                                ("model",)):
        if "tolerance" in flex and flex.get("n") != "auto":
            n = flex.get("n")
            has = (f"n = {n}" if n is not None else
                   f"the default n = {default('model.chain[].flexure.n')}")
            out.append(f"{where}{_path_text(path + ('flexure', 'tolerance'))} = "
                       f"{flex['tolerance']:.6g} has no effect: the flexure has {has}, and "
                       f"the tolerance is the target of n: auto only (accuracy.tolerance is "
                       f"the estimate's); give n: auto to refine to it, or remove the "
                       f"tolerance")
    return out


def file_warnings(data, where=""):
    """The warnings a scenario's ``data`` gives before anything is solved:
    :func:`section_warnings` and :func:`tolerance_warnings`."""
    return section_warnings(data, where) + tolerance_warnings(data, where)


def run_warnings(scenario, analyses=None):
    """The warnings of a run of ``scenario`` (a :class:`~sc_casadi.scenario.build.Scenario`),
    in the one form ``results.json``, the summary and ``sc-casadi validate`` give them:
    :func:`file_warnings` and :func:`free_pin_causes` of the file, or of each variant with
    its overrides applied, and,
    given ``analyses`` (the run's entries: a list, or one list per variant), the
    :func:`strain_warnings` of its answers. With variants each line names the variants it
    holds for (a grid repeats them). Without ``analyses``: the warnings that need no solve,
    those ``validate`` prints.

    >>> from sc_casadi.scenario import parse_scenario
    >>> sc = parse_scenario('''
    ... name: w
    ... model: {chain: [{flexure: {length: 1.0, EI: 1.0, n: 3, tolerance: 1.0e-6}}]}
    ... variants: [{name: a}, {name: b}]
    ... ''')
    >>> print(run_warnings(sc)[0].split(" has no effect")[0])
    every variant: model.chain[0].flexure.tolerance = 1e-06
    """
    if not scenario.variants:
        return file_warnings(scenario.data) + free_pin_causes(scenario) + (
            [] if analyses is None else strain_warnings(analyses))
    found = {}
    for k, v in enumerate(scenario.variants):
        for w in file_warnings(v.scenario.data) + free_pin_causes(v.scenario) + (
                [] if analyses is None else strain_warnings(analyses[k])):
            found.setdefault(w, []).append(v.name)
    count = len(scenario.variants)
    return [("every variant" if len(names) == count else
             f"variant{'s' if len(names) > 1 else ''} "
             + ", ".join(repr(n) for n in names[:5])
             + (f" and {len(names) - 5} more" if len(names) > 5 else "")) + f": {w}"
            for w, names in found.items()]


def strain_warnings(entries, where=""):
    """Warnings for the analyses of ``entries`` (results.json entries) whose flexures bend
    beyond :data:`MAX_STRAIN` (an equilibrium, a sweep's or a design's cases, those that
    converged): the largest strain per flexure per analysis."""
    out = []
    for i, e in enumerate(entries):
        cases = e.get("cases") if e.get("type") in ("sweep", "design") else [e]
        worst = {}
        for case in cases or []:
            if not isinstance(case, dict) or not case.get("converged"):
                continue  # a failed solve is reported as such
            for name, f in (case.get("flexures") or {}).items():
                strain = f.get("max_strain") if isinstance(f, dict) else None
                if _num(strain) and strain > worst.get(name, (0.0, None))[0]:
                    worst[name] = (strain, case.get("load_factor"))
        for name, (strain, factor) in worst.items():
            if strain <= MAX_STRAIN:
                continue
            at = f" at load factor {factor:.3g}" if _num(factor) else ""
            out.append(f"{where}analyses[{i}] ({e.get('type')}): flexure {name!r} bends to a "
                       f"strain of {100 * strain:.3g} %{at}, beyond the small-strain range "
                       f"of the model ({100 * MAX_STRAIN:g} % at most): the answer is not "
                       f"that of the real strip; check the section's units and the loads")
    return out


def limited(warnings):
    """``warnings`` without repeats, at most :data:`MAX_WARNINGS` and a count of the rest."""
    seen = list(dict.fromkeys(warnings))
    if len(seen) <= MAX_WARNINGS:
        return seen
    return seen[:MAX_WARNINGS] + [f"... and {len(seen) - MAX_WARNINGS} more warnings like "
                                  f"these"]


def _num(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _path_text(path):
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _flexures(node, path):
    """``(path to the chain item, flexure mapping)`` of every flexure under ``node``."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "flexure" and isinstance(value, dict):
                yield path, value
            else:
                yield from _flexures(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _flexures(value, path + (i,))
