"""The files the analyses write beside results.json (a design's optimised scenario).

Each analysis kind may offer files through :meth:`AnalysisKind.outputs`; :func:`write_outputs`
writes them and names each in its results entry.
"""

import json
from dataclasses import replace
from pathlib import Path

from ..fileio import atomic_write
from .analyses import REGISTRY, AnalysisKind
from .yamlio import edit_yaml, parse_path

__all__ = ["write_outputs", "previous_run", "remove_stale", "write_manifest",
           "other_scenario_note", "MANIFEST"]


def write_outputs(scenario, results, out_dir):
    """Write the files the analyses make beside results.json (a design's optimised scenario,
    :meth:`AnalysisKind.outputs`) into ``out_dir``, and name each in its entry (the key the
    kind gives, e.g. ``scenario_out``). With variants, each variant's file is written from
    the file's text with the variant's ``set`` applied and ``variants`` removed, and named
    after the variant (``<variant>-02-design.yaml``).

    Returns
    -------
    list of str
        The names of the files written.
    """
    def writes(entries):
        # Only kinds that override outputs write files (a design); the others need no text.
        return any(type(REGISTRY.get(e["type"])).outputs is not AnalysisKind.outputs
                   for e in entries if e["type"] in REGISTRY)

    jobs = []
    if not results.get("variants"):
        jobs.append((scenario, results["analyses"], ""))
    else:
        by_name = {v.name: v for v in scenario.variants}
        for vres in results["variants"]:
            if not writes(vres["analyses"]):
                continue  # a 1,000-variant grid of equilibria re-edits no file
            variant = by_name[vres["name"]]
            text = scenario.text
            if text:
                try:
                    text = edit_yaml(text, sets=[(parse_path(k), v) for k, v in
                                                 variant.set.items()], deletes=[("variants",)])
                except ValueError:
                    text = ""  # the kind then writes nothing
            jobs.append((replace(variant.scenario, text=text), vres["analyses"],
                         variant.name + "-"))
    written = []
    for sc, entries, prefix in jobs:
        for i, entry in enumerate(entries):
            kind = REGISTRY.get(entry["type"])
            if kind is None:
                continue
            files, note = kind.outputs(sc, entry, i, f"{prefix}{i + 1:02d}-{kind.name}")
            if note:
                entry["message"] = "; ".join(m for m in (entry.get("message"), note) if m)
            for key, (name, text) in files.items():
                atomic_write(Path(out_dir) / name, text.encode("utf-8"))
                entry[key] = name
                written.append(name)
    return written


# -- the output folder: what a run wrote, and nothing stale ---------------------------------

#: The file in an output folder that lists what the last run wrote there (hidden: it is the
#: folder's bookkeeping, not a result).
MANIFEST = ".sc-casadi-files.json"


def previous_run(out_dir):
    """What the last run wrote into ``out_dir``: ``{"scenario", "file", "files"}`` from its
    manifest (:data:`MANIFEST`); for a folder written before manifests, from its
    results.json (the files it names: plots, shapes, tables, a design's scenario). Empty
    files when neither is ours."""
    out_dir = Path(out_dir)
    try:
        data = json.loads((out_dir / MANIFEST).read_text(encoding="utf-8"))
        if isinstance(data, dict) and isinstance(data.get("files"), list):
            return {"scenario": data.get("scenario"), "file": data.get("file"),
                    "files": [f for f in data["files"] if isinstance(f, str)]}
    except (OSError, ValueError):
        pass
    try:
        data = json.loads((out_dir / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {"scenario": None, "file": None, "files": []}
    if not isinstance(data, dict) or "sc_casadi_version" not in data:
        return {"scenario": None, "file": None, "files": []}  # not ours: keep everything
    files = ["results.json"]
    for key in ("plots", "shapes", "tables"):
        files += [f for f in data.get(key) or [] if isinstance(f, str)]
    groups = [data.get("analyses") or []] + [v.get("analyses") or [] for v in
                                             data.get("variants") or [] if isinstance(v, dict)]
    for entries in groups:
        files += [e["scenario_out"] for e in entries
                  if isinstance(e, dict) and isinstance(e.get("scenario_out"), str)]
    return {"scenario": data.get("scenario"), "file": None, "files": files}


def remove_stale(out_dir, previous, written):
    """Delete the files the previous run wrote (``previous["files"]``) that this run did not
    (``written``): a plot of an analysis since removed, a variant's files. Only plain file
    names directly in ``out_dir``, regular files (never a folder, a link, or a file the
    manifest does not name). Returns the names removed, sorted."""
    out_dir = Path(out_dir)
    removed = []
    for name in sorted(set(previous) - set(written)):
        if not name or name != Path(name).name or name in (".", "..", MANIFEST):
            continue  # a path, not a name in this folder: not ours to touch
        path = out_dir / name
        try:
            if path.is_symlink() or not path.is_file():
                continue
            path.unlink()
            removed.append(name)
        except OSError:
            continue
    return removed


def write_manifest(out_dir, scenario, written):
    """Record in ``out_dir`` what this run wrote (the scenario's name and file, the file
    names), for the next run's :func:`remove_stale`."""
    data = {"written_by": "sc-casadi run", "scenario": scenario.name,
            "file": _source(scenario), "files": sorted(set(written))}
    atomic_write(Path(out_dir) / MANIFEST,
                 (json.dumps(data, indent=2) + "\n").encode("utf-8"))


def _source(scenario):
    file = getattr(scenario, "file", None)
    if not file or file.startswith("<"):
        return None
    return str(Path(file).resolve())


def other_scenario_note(out_dir, scenario, previous):
    """A note when ``out_dir`` held another scenario file's results (two files of one
    name), else empty."""
    mine = _source(scenario)
    theirs = previous.get("file")
    if mine and theirs and theirs != mine:
        return (f"{out_dir} held the results of {theirs} (scenario "
                f"{previous.get('scenario')!r}); they are replaced by those of {mine}: give "
                f"the scenarios different names, or run with --out")
    return ""
