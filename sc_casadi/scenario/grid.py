"""The grid summary of a design study: one row per variant, its grid values and the outputs
its analyses ask for, as ``results.json``'s ``grid`` table.

Outputs per analysis kind (column names are the key paths in each variant's entries):

============== ========================================================================
kind           columns
============== ========================================================================
equilibrium    its first point's (else last frame's) ``x``, ``y``, ``angle_deg``; of a
               spatial model ``x``, ``y``, ``z``
stiffness      the diagonal of ``cartesian_stiffness`` at its ``at``: ``[0][0]`` (x),
               ``[1][1]`` (y), ``[2][2]`` (angle); of a spatial model the six of x, y, z,
               rx, ry, rz
sweep          the last case's displacement of its point from rest
buckling       ``critical_load_factor``
============== ========================================================================

A value is null where that variant's analysis failed.

Examples
--------
>>> table = grid_table({"a": [1, 2]}, [
...     {"name": "a1", "set": {"a": 1}, "converged": True, "analyses": [
...         {"type": "buckling", "converged": True, "critical_load_factor": 2.5}]},
...     {"name": "a2", "set": {"a": 2}, "converged": False, "analyses": [
...         {"type": "buckling", "converged": False}]}],
...     {"method": "per-variant", "note": "", "fallback": []})
>>> table["columns"], table["rows"][1]
(['variant', 'converged', 'a', 'analyses[0].critical_load_factor'], ['a2', False, 2, None])
"""

__all__ = ["grid_table", "grid_outputs"]


def grid_outputs(entries):
    """``[(column name, (analysis index, key path tuple))]`` of the outputs of ``entries``
    (one variant's analyses, a converged one if possible)."""
    out = []
    for i, e in enumerate(entries):
        kind = e.get("type")
        if kind == "equilibrium":
            source = "points" if e.get("points") else "frames"
            names = list(e.get(source) or {})
            if names:
                name = names[0] if source == "points" else names[-1]
                axes = ("x", "y", "z") if "z" in e[source][name] else ("x", "y", "angle_deg")
                out += [(f"analyses[{i}].{source}.{name}.{c}", (i, (source, name, c)))
                        for c in axes]
        elif kind == "stiffness":
            size = len(e.get("cartesian_stiffness") or ()) or 3  # 6 x 6: a spatial model's
            out += [(f"analyses[{i}].cartesian_stiffness[{k}][{k}]",
                     (i, ("cartesian_stiffness", k, k))) for k in range(size)]
        elif kind == "sweep":
            out.append((f"analyses[{i}].curve.displacement[-1]",
                        (i, ("curve", "displacement", -1))))
        elif kind == "buckling":
            out.append((f"analyses[{i}].critical_load_factor", (i, ("critical_load_factor",))))
    return out


def _pick(entries, where):
    i, path = where
    node = entries[i] if i < len(entries) else None
    if node is None or not node.get("converged"):
        return None
    for key in path:
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            return None
    return node if isinstance(node, (int, float)) and not isinstance(node, bool) else None


def grid_table(grid, variants, method):
    """The ``grid`` entry of results.json.

    Parameters
    ----------
    grid : dict
        The file's ``variants.grid``: key path -> list of values.
    variants : list of dict
        The results' ``variants`` entries, in grid order (the last key fastest).
    method : dict
        Which path solved the variants (``method``, ``note``, ``fallback``...).

    Returns
    -------
    dict
        ``keys`` (the key paths), ``values`` (each key's values), ``shape`` (the number of
        values per key), ``method``, ``columns`` (``variant``, ``converged``, the keys, then
        the outputs) and ``rows`` (one list per variant, in the order of ``columns``).
    """
    keys = list(grid)
    ref = next((v for v in variants if v["converged"]), variants[0] if variants else None)
    outputs = grid_outputs(ref["analyses"]) if ref else []
    rows = []
    for v in variants:
        row = [v["name"], bool(v["converged"])] + [v["set"].get(k) for k in keys]
        row += [_pick(v["analyses"], where) for _, where in outputs]
        rows.append(row)
    return {"keys": keys, "values": [list(grid[k]) for k in keys],
            "shape": [len(grid[k]) for k in keys], "method": method,
            "columns": ["variant", "converged"] + keys + [name for name, _ in outputs],
            "rows": rows}
