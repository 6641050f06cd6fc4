"""The ``sc-casadi`` command line (also ``python -m sc_casadi``).

::

    sc-casadi run SCENARIO.yaml [--out DIR] [--no-plots] [--shapes] [--quiet]
    sc-casadi validate SCENARIO.yaml
    sc-casadi schema {scenario,spatial,results}
    sc-casadi cache {info,clear}
    sc-casadi export SCENARIO.yaml --c DIR [--at POINT]
    sc-casadi --version

Exit status
-----------
"""

import argparse
import json
import os
import re
import sys
import textwrap
from pathlib import Path

from ..errors import ScenarioError
from ..version import __version__
from .exitcodes import (
    EXIT_FAILED,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    exit_status_text,
)

__all__ = ["main", "build_parser", "format_summary", "EXIT_OK", "EXIT_FAILED", "EXIT_INVALID",
           "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

# The docstring's exit status and the --help epilog: one table, in exitcodes.py.
__doc__ += exit_status_text() + "\n"

_EPILOG = f"""\
exit status:
{exit_status_text(indent="  ")}

The scenario format: docs/scenario-format.md, or `sc-casadi schema scenario`.
"""


def _scenario_command(sub, name, help, description):
    """The subcommand ``name`` of one scenario file (its first argument; the exit status and
    the format's docs in its help)."""
    cmd = sub.add_parser(name, help=help, description=description, epilog=_EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    cmd.add_argument("scenario", metavar="SCENARIO.yaml", help="the scenario file")
    return cmd


def build_parser():
    parser = argparse.ArgumentParser(
        prog="sc-casadi",
        description="Large-deflection statics of flexure mechanisms with the smooth curvature "
                    "model: run the analyses of a YAML scenario file.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"sc-casadi {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    run = _scenario_command(
        sub, "run",
        help="run the analyses of a scenario and write results.json and plots",
        description=(
            "Validate SCENARIO.yaml, run its analyses in order (equilibrium, stiffness, "
            "buckling, sweep, design), print a summary, and write DIR/results.json "
            "(atomically) and, unless --no-plots, one PNG plot per analysis beside it. A sweep "
            "shows a progress bar when stderr is a terminal."
        ),
    )
    run.add_argument("--out", metavar="DIR",
                     help="output folder (created if missing); default results/<name>/ in the "
                          "current folder, <name> being the scenario's name")
    run.add_argument("--no-plots", action="store_true", help="write results.json only")
    run.add_argument("--shapes", action="store_true",
                     help="add every flexure's sampled centre line to each equilibrium in "
                          "results.json and write them as CSV files beside it (planar "
                          "models without contacts along flexures)")
    run.add_argument("-q", "--quiet", action="store_true",
                     help="no summary on stdout (errors still go to stderr)")

    _scenario_command(
        sub, "validate",
        help="check a scenario file without solving",
        description=(
            "Check SCENARIO.yaml: YAML syntax, the schema (types, ranges, unknown keys), cross "
            "references (points, frames, joints) and the model's own checks. Nothing is "
            "solved and nothing is written; the warnings a run would give before it solves "
            "(a flexure tolerance without n: auto, a section that is not slender) go to "
            "stderr. Exit 0 if valid, 2 if not."
        ),
    )

    sch = sub.add_parser(
        "schema",
        help="print the JSON Schema of scenario files or of results.json",
        description="Print a JSON Schema (Draft 2020-12), e.g. for editor completion.",
    )
    sch.add_argument("which", choices=("scenario", "spatial", "results"), nargs="?",
                     default="scenario",
                     help="which schema: scenario (the planar format, the default), spatial "
                          "(files with model: {space: spatial}) or results")

    cache = sub.add_parser(
        "cache",
        help="show or empty the disk cache of compiled kernels",
        description=(
            "Compiled C kernels (the batch solver's) are kept in the user cache folder, or "
            "$SC_CASADI_CACHE if set, so that later processes load them without compiling. "
            "'info' prints the folder, the number of libraries and their size, and the C "
            "compiler; 'clear' deletes the libraries."
        ),
    )
    cache.add_argument("action", choices=("info", "clear"), nargs="?", default="info",
                       help="what to do (default: info)")

    exp = _scenario_command(
        sub, "export",
        help="write self-contained C of a scenario's solver, poses and stiffness",
        description=(
            "Generate DIR/<name>.c and DIR/<name>.h (<name>: the scenario's name as a C "
            "identifier) for a controller: the chain's equilibrium solver (warm-started "
            "Newton with its verification flags), tip, frame and point poses, and the "
            "Cartesian stiffness at a point, with the parameter vector and the load values "
            "as inputs. Plain C99, no CasADi at run time; the header comment lists the "
            "inputs, outputs and the parameter layout. See docs/export.md."
        ),
    )
    exp.add_argument("--c", metavar="DIR", required=True, dest="c_dir",
                     help="output folder of the C source and header (created if missing)")
    exp.add_argument("--at", metavar="POINT",
                     help="point or frame of the Cartesian stiffness (default: the scenario's "
                          "first stiffness analysis's point, else the last frame)")
    exp.add_argument("--substeps", type=int, default=16, metavar="N",
                     help="load increments of the equilibrium solver (default 16)")
    exp.add_argument("--iterations", type=int, default=4, metavar="N",
                     help="Newton steps per increment (default 4; substeps x iterations at "
                          "most 1024)")
    exp.add_argument("--name", metavar="PREFIX",
                     help="C prefix of the files and functions (default: the scenario's name "
                          "as a C identifier); a letter first, then letters, digits and "
                          "single underscores, not ending with '_'")

    pap = sub.add_parser(
        "paper",
        help="regenerate the paper's validation figures (the README's plots/)",
        description=(
            "Reproduce Odhner & Dollar's validation studies against the exact elastica: tip "
            "errors of cases A/B/C (figs. 6-7), the tendon finger against 16 rotational links "
            "(fig. 8, table I), buckling convergence and post-buckling, and tip error against "
            "the number of coordinates; writes PNGs and summary.md with the numbers."
        ),
    )
    pap.add_argument("--out", metavar="DIR", default="plots",
                     help="output folder (default: plots)")
    pap.add_argument("--scenarios", metavar="DIR", default="scenarios",
                     help="the source checkout's scenarios folder, whose finger and designed "
                          "finger two figures draw (default: scenarios)")
    return parser


def _cmd_paper(args):
    from ..validation.paper import main as paper_main

    if _output_folder(args.out) is None:
        return EXIT_INVALID
    return paper_main(["--out", args.out, "--scenarios", args.scenarios])


def _output_folder(text, default=None, option="--out"):
    """The output folder ``text`` names (``default`` when the option was not given),
    created and writable; else None, with the reason printed. Empty text is an error, not
    "the default"."""
    if text is not None and not text.strip():
        problem = (f"{option} needs a folder name, got an empty string; leave {option} out "
                   "for the default")
    else:
        out = Path(text) if text is not None else default
        problem = _prepare_out(out, option)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return None
    return out


def _load(path):
    """The scenario in ``path``, or None with its errors printed."""
    from ..scenario import load_scenario

    try:
        return load_scenario(path)
    except ScenarioError as exc:
        _print_scenario_error(exc)
        return None


def printable(text):
    """``text`` with control characters other than newlines escaped (``\\x1b``, ``\\x07``):
    a description or a message from a file must not drive the user's terminal."""
    return _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)


_CONTROL = re.compile("[\x00-\x09\x0b-\x1f\x7f-\x9f]")


def _print_scenario_error(exc):
    print(f"error: {exc}", file=sys.stderr)
    more = getattr(exc, "more", [])
    for other in more[:5]:
        print(f"  also: {other}", file=sys.stderr)
    if len(more) > 5:
        print(f"  ... and {len(more) - 5} more", file=sys.stderr)


def _load_checked(path):
    """:func:`_load`, then each analysis kind's own checks (a design's variables and
    quantities, at their key paths): the scenario, or None with the errors printed. One
    check for ``validate`` and ``run``: a file ``validate`` refuses is never half run."""
    from ..scenario.schema import has_check

    sc = _load(path)
    if sc is None:
        return None
    if any(has_check(a.kind, a.options) for a in sc.analyses):  # analysis code only then
        from ..scenario.analyses import check_analyses

        try:
            check_analyses(sc)
        except ScenarioError as exc:
            _print_scenario_error(exc)
            return None
    return sc


def _cmd_validate(args):
    sc = _load_checked(args.scenario)
    if sc is None:
        return EXIT_INVALID
    chain = sc.chain
    print(f"{args.scenario}: valid scenario {sc.name!r}: {len(chain.elements)} element"
          f"{_s(chain.elements)}, {chain.nq} coordinate{_s(range(chain.nq))}, "
          f"{len(chain.points)} point{_s(chain.points)}, {len(sc.loads)} load{_s(sc.loads)}, "
          f"{len(sc.analyses)} analys{'e' if len(sc.analyses) != 1 else 'i'}s "
          f"({', '.join(a.kind for a in sc.analyses)})"
          + (f", {len(sc.variants)} variant{_s(sc.variants)} "
             f"({', '.join(v.name for v in sc.variants[:10])}"
             f"{f', ... {len(sc.variants) - 10} more' if len(sc.variants) > 10 else ''})"
             if sc.variants else ""))
    from ..scenario.diagnosis import limited, run_warnings

    for w in limited(run_warnings(sc)):  # those a run gives before it solves anything
        print(printable(f"warning: {w}"), file=sys.stderr)
    return EXIT_OK


def _s(seq):
    return "" if len(seq) == 1 else "s"


def _prepare_out(out, option="--out"):
    """Create the output folder and check it is writable; an error message or None."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        return f"cannot use {option} {out}: it exists and is not a folder"
    except OSError as exc:
        return f"cannot create the output folder {out}: {exc.strerror or exc}"
    if not out.is_dir():
        return f"cannot use {option} {out}: it is not a folder"
    if not os.access(out, os.W_OK | os.X_OK):
        return f"cannot write to the output folder {out}: permission denied"
    return None


def _cmd_run(args):
    from ..scenario import run_scenario, write_results

    sc = _load_checked(args.scenario)
    if sc is None:
        return EXIT_INVALID
    from ..scenario.spatial import is_spatial

    spatial = is_spatial(sc.data)
    if args.shapes and (spatial or sc.contacts):
        # The shapes are a planar flexure's sampled x, y, angle and curvature: neither a
        # spatial model nor the contact solver's split strips give them (a spatial one
        # failed inside each analysis, a contact model wrote none).
        why = ("a spatial model's centre lines are 3-D poses: its plots draw them"
               if spatial else
               "with contacts along flexures the strips are split where they touch: "
               "results.json's contacts.NAME.strip holds each one sampled (s, x, y)")
        print(f"error: {args.scenario}: --shapes samples the centre lines of a planar "
              f"model's flexures (x, y, angle, curvature) and {why}; run without --shapes",
              file=sys.stderr)
        return EXIT_INVALID
    out = _output_folder(args.out, Path("results") / sc.name)
    if out is None:
        return EXIT_INVALID

    target = out / "results.json"
    if target.exists() and not target.is_file():
        print(f"error: cannot write {target}: it is a folder, not a file; remove it or "
              f"choose another --out", file=sys.stderr)
        return EXIT_INVALID

    progress = bool(getattr(sys.stderr, "isatty", lambda: False)())
    run = run_scenario(sc, progress=progress, shapes=args.shapes)
    results = run.results
    problems = list(run.internal_errors)
    from ..scenario import outputs

    previous = outputs.previous_run(out)  # what the last run here wrote: replaced below
    try:
        written = outputs.write_outputs(sc, results, out)  # a design's optimised scenario
        plots = []
        if not args.no_plots:
            from ..scenario.plots import plot_results

            plots, plot_problems = plot_results(sc, results, out)
            problems += [f"internal error: {p}" for p in plot_problems]
        results["plots"] = sorted(plots)
        if args.shapes:
            from ..scenario.shapes import write_shapes

            results["shapes"] = write_shapes(results, out)
        from ..scenario.tables import write_tables

        results["tables"] = write_tables(results, out, sc.units)
        path = write_results(results, out)
        written = ["results.json", *written, *plots, *results.get("shapes", []),
                   *results["tables"]]
        outputs.remove_stale(out, previous["files"], written)  # nothing stale left
        outputs.write_manifest(out, sc, written)
    except OSError as exc:
        print(f"error: cannot write the results into {out}: {exc.strerror or exc}"
              + (f" ({exc.filename})" if exc.filename else ""), file=sys.stderr)
        return EXIT_INVALID
    note = outputs.other_scenario_note(out, sc, previous)
    if note:
        print(printable(f"note: {note}"), file=sys.stderr)

    if not args.quiet:
        print(printable(format_summary(sc, results, path, out, results["plots"])))
    else:
        for w in results.get("warnings") or []:
            print(printable(f"warning: {w}"), file=sys.stderr)
    for f in results["failures"]:
        if f["message"].startswith("internal error"):
            continue  # reported once, below
        variant = f"variant {f['variant']!r}: " if "variant" in f else ""
        print(printable(f"error: {variant}analysis {f['index'] + 1} ({f['type']}, "
                        f"analyses[{f['index']}]) failed: {f['message']}"), file=sys.stderr)
    for p in problems:
        print(f"sc-casadi: {p}", file=sys.stderr)
    if problems:
        return EXIT_INTERNAL
    return EXIT_OK if results["converged"] else EXIT_FAILED


def _cmd_schema(args):
    from ..scenario.results_schema import RESULTS_SCHEMA
    from ..scenario.schema import SCENARIO_SCHEMA

    schema = SCENARIO_SCHEMA if args.which == "scenario" else RESULTS_SCHEMA
    if args.which == "spatial":
        from ..scenario.spatial import SPATIAL_SCENARIO_SCHEMA as schema
    print(json.dumps(schema, indent=2))
    return EXIT_OK


def _cmd_export(args):
    from ..errors import ScCasadiError
    from ..solve.export import export_c

    sc = _load(args.scenario)
    if sc is None or _output_folder(args.c_dir, option="--c") is None:
        return EXIT_INVALID
    if sc.auto_n:
        from ..scenario.build import element_paths
        from ..scenario.yamlio import Doc

        flex = sorted(sc.auto_n)[0]
        where = element_paths(sc.data["model"])[flex][0] + ("n",)
        _print_scenario_error(Doc(sc.file, sc.lines).error(
            where, f"export writes one n per flexure, and n: auto chooses n at each load when "
                   f"the scenario runs: give flexure {flex!r} a number (the n that sc-casadi run "
                   f"reaches is the length of q.{flex} in its results.json)"))
        return EXIT_INVALID
    if sc.data["model"].get("contacts"):  # point contacts and those along flexures alike
        from ..scenario.yamlio import Doc

        _print_scenario_error(Doc(sc.file, sc.lines).error(
            ("model", "contacts", 0),
            "export takes closures but not contacts: a contact is an inequality whose active "
            "set (touching or not) IPOPT, or for a contact along a flexure the contact "
            "solver, decides, and neither has a self-contained C form; export the mechanism "
            "without its contacts (a copy of the file without model.contacts)"))
        return EXIT_INVALID
    if args.name is None:  # the prefix from the file's name: refused at its key and line
        from ..scenario.yamlio import Doc
        from ..solve.export import c_prefix

        try:
            c_prefix(sc.name, "the scenario name")
        except ScCasadiError as exc:
            _print_scenario_error(Doc(sc.file, sc.lines).error(
                ("name",), f"{exc} (or keep the name and give the prefix with --name)"))
            return EXIT_INVALID
    at = args.at
    if at is None:
        at = next((a.options.get("at") for a in sc.analyses if a.kind == "stiffness"), None)
    try:
        out = export_c(sc.chain, sc.loads, args.c_dir, args.name or sc.name, at=at,
                       substeps=args.substeps, iterations=args.iterations,
                       description=sc.description or "")
    except ScCasadiError as exc:
        print(f"error: {args.scenario}: {exc}", file=sys.stderr)
        return EXIT_INVALID
    print(f"{args.scenario}: wrote {', '.join(str(p) for p in out.files)}: "
          f"{', '.join(f.name() for f in out.functions)} (nq = {sc.chain.nq}, "
          f"np = {out.parameters.size}, nl = {out.load_values.size}; stiffness at {out.at!r})")
    return EXIT_OK


def _cmd_cache(args):
    from ..solve.compile import cache_info, clear_disk_cache

    if args.action == "clear":
        removed = clear_disk_cache()
        info = cache_info()
        print(f"removed {removed} compiled librar{'y' if removed == 1 else 'ies'} from "
              f"{info['folder']}")
        return EXIT_OK
    info = cache_info()
    print(f"folder:    {info['folder']}")
    print(f"libraries: {info['libraries']} ({_size(info['bytes'])})")
    compiler = info["compiler"] or "none"
    if info["compiler_version"]:
        compiler += f" ({info['compiler_version']})"
    print(f"compiler:  {compiler}")
    if info["refused"]:
        print(f"refused:   {info['refused']} (kernels go to a private folder of each process)")
    if info["note"]:
        print(f"note:      {info['note']}")
    return EXIT_OK


def _size(n):
    for unit in ("bytes", "KiB", "MiB"):
        if n < 1024 or unit == "MiB":
            return f"{n} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} GiB"


# -- the human summary --------------------------------------------------------------------------

def format_summary(scenario, results, path, out, plots=()):
    """The human summary printed by ``run``: one block of key numbers per analysis.

    Each analysis kind writes its entry's block (:meth:`AnalysisKind.summary_lines`). With
    variants: one such block per variant, then the kinds' tables that compare the variants
    (:meth:`AnalysisKind.comparison_lines`: per equilibrium analysis the pose of its first
    point, else its last frame; per buckling analysis the critical load factor).
    """
    lu, fu = scenario.units["length"], scenario.units["force"]
    variants = results.get("variants")
    if not variants:
        entries = results["analyses"]
        lines = [f"scenario {results['scenario']}: {_count(entries, results['failures'])}"]
        lines += [f"warning: {w}" for w in results.get("warnings") or []]
        lines += _analyses_lines(entries, lu, fu)
    else:
        total = sum(len(v["analyses"]) for v in variants)
        n = len(variants[0]["analyses"]) if variants else 0
        lines = [f"scenario {results['scenario']}: {len(variants)} variant{_s(variants)} x "
                 f"{n} analys{'e' if n != 1 else 'i'}s, "
                 + (f"{len(results['failures'])} of {total} FAILED" if results["failures"]
                    else "all succeeded")]
        lines += [f"warning: {w}" for w in results.get("warnings") or []]
        grid = results.get("grid")
        shown = variants[:1] if grid else variants  # a grid: its first variant, then its table
        for v in shown:
            notes = [v["description"]] if v.get("description") else []
            if not v["set"]:
                notes.append("the file as written")
            lines.append(f"== variant {v['name']}"
                         + (f" ({'; '.join(notes)})" if notes else "")
                         + f": {_count(v['analyses'], v['failures'])}")
            changes = ", ".join(f"{k} = {_value(val)}" for k, val in v["set"].items())
            if changes:
                lines += textwrap.wrap(changes, width=96, initial_indent="     set ",
                                       subsequent_indent="         ", break_long_words=False,
                                       break_on_hyphens=False)
            lines += _analyses_lines(v["analyses"], lu, fu)
        lines += _grid_lines(grid, results["failures"]) if grid else _comparison_lines(
            variants, lu, fu)
    lines.append(f"results: {path}")
    if results.get("tables"):
        lines.append(f"tables:  {', '.join(str(Path(out) / t) for t in results['tables'])}")
    if plots:
        lines.append(f"plots:   {', '.join(str(Path(out) / p) for p in plots)}")
    return "\n".join(lines)


# A grid's table on screen: all rows up to this many, else the first and last few (the whole
# table is results.json's "grid" and the heat map grid.png).
GRID_ROWS_SHOWN = 40


def _grid_lines(grid, failures):
    """The grid's table (results.json ``grid``): a row per variant, its values and outputs."""
    from ..scenario.text import number, table

    columns = grid["columns"]
    # a spatial model's 6 x 6 (x, y, z and the small rotations rx, ry, rz)
    spatial = any(c.endswith("cartesian_stiffness[5][5]") or c.endswith(".z") for c in columns)
    axes = ("x", "y", "z", "rx", "ry", "rz") if spatial else ("x", "y", "t")

    def head(column):
        # Short headers: "analyses[0].points.pad.x" -> "pad.x", a key path's last part,
        # "analyses[1].cartesian_stiffness[0][1]" -> "K_xy" (the legend below says which).
        rest = column.split("].", 1)[1] if column.startswith("analyses[") else column
        if rest.startswith("cartesian_stiffness["):
            a, b = (int(x) for x in rest[len("cartesian_stiffness["):-1].split("]["))
            return "K_" + axes[a] + axes[b]
        if rest.startswith(("points.", "frames.")):
            return rest.split(".", 1)[1]
        return re.sub(r"^.*\.", "", rest) or rest

    value = [i for i, c in enumerate(columns) if c not in ("variant", "converged")]
    rows = grid["rows"]
    picked = (list(enumerate(rows)) if len(rows) <= GRID_ROWS_SHOWN else
              list(enumerate(rows))[:GRID_ROWS_SHOWN - 5] + [None]
              + list(enumerate(rows))[-5:])
    cells = [tuple(["variant"] + [head(columns[i]) for i in value])]
    for item in picked:
        if item is None:
            cells.append(tuple(["..."] + ["" for _ in value]))
            continue
        _, row = item
        mark = "" if row[columns.index("converged")] else " FAILED"
        cells.append(tuple([f"{row[0]}{mark}"] + [number(row[i], 6) if isinstance(
            row[i], (int, float)) and not isinstance(row[i], bool) else str(row[i])
            for i in value]))
    method = grid.get("method", {})
    lines = [f"== grid {' x '.join(str(n) for n in grid['shape'])} of "
             f"{', '.join(grid['keys'])}: {len(rows)} variants"
             + (f", on the {method['method']} path" if method.get("method") else "")
             + (f" ({len(method['fallback'])} fell back to IPOPT)"
                if method.get("fallback") else "")]
    lines += table(cells)
    if any(columns[i].split("].", 1)[-1].startswith("cartesian_stiffness") for i in value):
        lines.append("     K_ab: the Cartesian stiffness at the stiffness analysis's point "
                     + ("(a, b of x, y, z and the rotations rx, ry, rz)" if spatial else
                        "(a, b of x, y, t = angle)"))
    if len(rows) > GRID_ROWS_SHOWN:
        lines.append(f"     ({len(rows) - GRID_ROWS_SHOWN + 1} rows not shown: results.json "
                     "\"grid\" has them all)")
    if failures:
        lines.append(f"     failed: {', '.join(str(f) for f in failures[:10])}"
                     + (" ..." if len(failures) > 10 else ""))
    return lines


def _count(entries, failures):
    state = "all succeeded" if not failures else f"{len(failures)} of {len(entries)} FAILED"
    return f"{len(entries)} analys{'e' if len(entries) != 1 else 'i'}s, {state}"


def _value(value, limit=40):
    text = json.dumps(value, separators=(", ", ": "))
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _analyses_lines(entries, lu, fu):
    """Each entry's summary lines, as its analysis kind writes them."""
    from ..scenario.analyses import REGISTRY, AnalysisKind

    lines = []
    for i, e in enumerate(entries):
        # An entry of an unknown kind (none today) still gets its state and note.
        kind = REGISTRY.get(e["type"]) or AnalysisKind()
        lines += kind.summary_lines(e, lu, fu, label=f"[{i + 1}] {e['type']}")
    return lines


def _comparison_lines(variants, lu, fu):
    """Per analysis kind (in the registry's order), per analysis: lines comparing variants."""
    from ..scenario.analyses import REGISTRY

    lines = []
    for kind in REGISTRY.values():
        for i, first in enumerate(variants[0]["analyses"]):
            if first["type"] == kind.name:
                lines += kind.comparison_lines(variants, i, lu, fu)
    return lines


# -- entry point ------------------------------------------------------------------------------

def main(argv=None):
    """Run the command line; return the exit status (see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors (argparse exits 2)
        return exc.code if isinstance(exc.code, int) else EXIT_INVALID
    try:
        return {"run": _cmd_run, "validate": _cmd_validate, "schema": _cmd_schema,
                "cache": _cmd_cache, "export": _cmd_export, "paper": _cmd_paper}[args.command](args)
    except KeyboardInterrupt:
        print("sc-casadi: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # noqa: BLE001 - never a traceback for users
        if os.environ.get("SC_CASADI_DEBUG"):
            raise
        text = " ".join(str(exc).split())
        print(f"sc-casadi: internal error: {type(exc).__name__}: {text} (this is a bug in "
              f"sc_casadi; SC_CASADI_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
