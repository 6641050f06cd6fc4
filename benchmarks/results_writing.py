"""Writing the results of a large study: a 10,000-case sweep's whole ``sc-casadi run
--no-plots`` against the same run writing nothing.

scenarios/force-deflection-sweep.yaml with ``num: 10000`` (2,000 in ``--quick``): its sweep
takes the compiled batch path. Timed in this process, round-robin after one untimed round
of each (the compiled kernels loaded, the caches warm):

* **the whole command**: ``sc-casadi run FILE --out DIR --no-plots -q`` (``cli.main``):
  reading and checking the file, the analyses, then results.json (15 MB), table.csv (one
  row per case) and the folder's manifest;
* **the same run writing nothing**: ``load_scenario`` and ``run_scenario``, the steps of
  the command before it writes (so the difference is the writing, and the command's own
  small overhead);
* and the writing alone: ``results_json`` (orjson) and the table, against the standard
  library's C encoder on the same layout (what results.json cost before).

The issue's target: the whole command within 1.5x of the run writing nothing.

Run: ``python benchmarks/results_writing.py [--quick] [--out DIR]``.
"""

import json
import re
import statistics
import tempfile
import time
from pathlib import Path

import _pin_threads  # noqa: F401  (first: pins BLAS threads before numpy loads)
from common import REPO, Study, fmt_time, study_main

TARGET = 1.5


def _sweep_file(folder, cases):
    text = (REPO / "scenarios" / "force-deflection-sweep.yaml").read_text()
    text = text.replace("num: 40", f"num: {cases}")
    path = Path(folder) / "sweep.yaml"
    path.write_text(text)
    return path


def _stdlib_results_json(results):
    """results.json's layout by the standard library's C encoder (one compact item a line
    for long lists), for comparison: the encoding before orjson."""
    from sc_casadi.scenario.results import jsonable, long_list_standins

    encoder = json.JSONEncoder(allow_nan=False, ensure_ascii=False)
    marked, long_lists = long_list_standins(results, "@@")
    text = json.dumps(jsonable(marked), indent=2, allow_nan=False, ensure_ascii=False)
    return re.sub(r'"@@(\d+)"', lambda m: "[\n" + ",\n".join(
        encoder.encode(v) for v in long_lists[int(m.group(1))]) + "\n]", text).encode("utf-8")


def run(quick=False, out=None):
    from sc_casadi.cli import main
    from sc_casadi.scenario import load_scenario, run_scenario
    from sc_casadi.scenario.results import results_json
    from sc_casadi.scenario.tables import write_tables

    study = Study("results_writing", "Writing a large study's results: results.json and "
                                     "table.csv")
    cases = 2000 if quick else 10_000
    repeats = 2 if quick else 5
    with tempfile.TemporaryDirectory(prefix="sc_casadi_writing_") as tmp:
        path = _sweep_file(tmp, cases)
        target = Path(tmp) / "out"

        def command():
            code = main(["run", str(path), "--out", str(target), "--no-plots", "-q"])
            assert code == 0, code

        def nothing():
            res = run_scenario(load_scenario(path))
            assert res.converged
            return res

        res = nothing()  # the untimed round: kernels compiled or loaded
        command()
        whole, bare = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            command()
            whole.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            res = nothing()
            bare.append(time.perf_counter() - t0)
        data = json.loads((target / "results.json").read_text())
        assert len(data["analyses"][0]["cases"]) == cases
        assert data["analyses"][0]["solve_path"]["method"] == "batch"
        size = (target / "results.json").stat().st_size
        table_size = (target / "table.csv").stat().st_size

        def best(fn):
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                fn()
                times.append(time.perf_counter() - t0)
            return statistics.median(times)

        t_orjson = best(lambda: results_json(res.results))
        t_stdlib = best(lambda: _stdlib_results_json(res.results))
        t_table = best(lambda: write_tables(res.results, tmp))
        assert json.loads(results_json(res.results)) == json.loads(
            _stdlib_results_json(res.results))

    t_whole, t_bare = statistics.median(whole), statistics.median(bare)
    ratio = t_whole / t_bare
    t = study.table(f"A {cases:,}-case sweep: the whole command against the run writing "
                    f"nothing (median of {repeats}, round-robin, in one process)",
                    ["what", "median", "min", "ratio to the run writing nothing",
                     f"target (<= {TARGET}x)"])
    t.add("sc-casadi run --no-plots -q (results.json, table.csv, manifest)",
          fmt_time(t_whole), fmt_time(min(whole)), f"{ratio:.2f}x",
          "met" if ratio <= TARGET else "MISSED")
    t.add("load_scenario + run_scenario (writes nothing)", fmt_time(t_bare),
          fmt_time(min(bare)), "1.00x", "")
    w = study.table("The writing alone (median)", ["what", "time", "size", "per case"])
    w.add("results.json by orjson (results_json)", fmt_time(t_orjson),
          f"{size / 1e6:.1f} MB", fmt_time(t_orjson / cases))
    w.add("results.json by the standard library's C encoder (before)", fmt_time(t_stdlib),
          "", fmt_time(t_stdlib / cases))
    w.add("table.csv (write_tables)", fmt_time(t_table), f"{table_size / 1e6:.1f} MB",
          fmt_time(t_table / cases))
    study.headlines = [
        f"{cases:,}-case sweep: the whole `sc-casadi run --no-plots` takes {ratio:.2f}x the "
        f"run writing nothing ({fmt_time(t_whole)} against {fmt_time(t_bare)}; target "
        f"{TARGET}x)",
        f"results.json by orjson in {fmt_time(t_orjson)}, {t_stdlib / t_orjson:.1f}x faster "
        f"than the standard library's encoder ({fmt_time(t_stdlib)}); table.csv in "
        f"{fmt_time(t_table)}"]
    study.data = {"cases": cases, "repeats": repeats, "whole": whole, "bare": bare,
                  "ratio": ratio, "results_json_orjson": t_orjson,
                  "results_json_stdlib": t_stdlib, "table": t_table, "bytes": size,
                  "table_bytes": table_size, "target": TARGET}
    return study


if __name__ == "__main__":
    study_main(run, description=__doc__.splitlines()[0])
