"""``--shapes``: every flexure's sampled centre line as CSV files beside results.json, one per
analysis that has equilibria (an equilibrium, each case of a sweep), for CAD and other
plotting tools.

Columns: ``load_factor, flexure, s, x, y, angle_deg, curvature, stress`` (stress empty
without a section); rows in chain order, each flexure from its base (``s = 0``) to its tip.
Files: ``NN-KIND-shapes.csv`` (with variants ``VARIANT-NN-KIND-shapes.csv``), NN the
analysis's 1-based position.
"""

import csv
import io
from pathlib import Path

from ..fileio import atomic_write

__all__ = ["write_shapes", "shape_rows", "COLUMNS"]

COLUMNS = ("load_factor", "flexure", "s", "x", "y", "angle_deg", "curvature", "stress")


def shape_rows(entry):
    """The CSV rows of one results.json entry (an equilibrium or a sweep), or none."""
    cases = entry.get("cases") if entry.get("type") == "sweep" else [entry]
    rows = []
    for case in cases or []:
        for name, c in (case.get("shapes") or {}).items():
            stress = c.get("stress") or [None] * len(c["s"])
            for i in range(len(c["s"])):
                rows.append((case.get("load_factor"), name, c["s"][i], c["x"][i], c["y"][i],
                             c["angle_deg"][i], c["curvature"][i], stress[i]))
    return rows


def write_shapes(results, out):
    """Write the CSV files of every entry with shapes into ``out``; their names, sorted."""
    groups = [("", results.get("analyses") or [])]
    groups += [(f"{v['name']}-", v["analyses"]) for v in results.get("variants") or []]
    names = []
    for prefix, entries in groups:
        for i, entry in enumerate(entries):
            rows = shape_rows(entry)
            if not rows:
                continue
            text = io.StringIO()
            writer = csv.writer(text, lineterminator="\n")
            writer.writerow(COLUMNS)
            writer.writerows(["" if v is None else repr(v) if isinstance(v, float) else v
                              for v in row] for row in rows)
            name = f"{prefix}{i + 1:02d}-{entry['type']}-shapes.csv"
            atomic_write(Path(out) / name, text.getvalue().encode())
            names.append(name)
    return sorted(names)
