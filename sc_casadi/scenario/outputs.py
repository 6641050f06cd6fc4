"""The files the analyses write beside results.json (a design's optimised scenario).

Each analysis kind may offer files through :meth:`AnalysisKind.outputs`; :func:`write_outputs`
writes them and names each in its results entry.
"""

from dataclasses import replace
from pathlib import Path

from ..fileio import atomic_write
from .analyses import REGISTRY, AnalysisKind
from .yamlio import edit_yaml, parse_path

__all__ = ["write_outputs"]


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
