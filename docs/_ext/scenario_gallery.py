"""The scenario gallery: one page per file of ``scenarios/``, generated at build time.

Each page shows the file's header comment (what it shows, its units, the numbers to expect
and their reference), its YAML, the summary ``sc-casadi run`` prints for it and the plots it
writes. The runs use the command line itself (``python -m sc_casadi run FILE --out DIR``),
two at a time; a run is kept in ``docs/_build/gallery-runs/<name>/`` and reused while the
scenario file and the package's sources are unchanged (a hash of both), so a rebuild of the
prose does not run the solvers again. A scenario whose run fails (exit status other than 0)
is a build warning, so ``sphinx -W`` fails.

The pages are written to ``docs/gallery/`` (git-ignored) before Sphinx reads the sources.
"""

import hashlib
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml
from sphinx.util import logging

LOG = logging.getLogger(__name__)
DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
SCENARIOS = ROOT / "scenarios"
PAGES = DOCS / "gallery"
RUNS = DOCS / "_build" / "gallery-runs"
#: How many scenarios run at once (the CI machine has two cores).
WORKERS = 2


def header(text):
    """The leading comment block of a YAML file, without the ``#`` (lines in order)."""
    out = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        out.append(line[2:] if line.startswith("# ") else line[1:])
    return out


#: The machine-checked claim lines of a header (docs/claims.md): ``let NAME = ...`` and
#: ``check: ...``; the page hides them and says where they are.
CLAIM_LINE = re.compile(r"^\s+(let [A-Za-z_][A-Za-z0-9_]* = |check: )")


def shown_header(lines):
    """The header lines a reader sees: without the claim lines and the paragraph that
    introduces them ("Checked (tests/test_scenario_claims.py ...):"), replaced by one line
    naming the test that holds them."""
    out, skipping, noted = [], False, False
    for line in lines:
        if line.startswith("Checked ("):
            skipping = True
            continue
        if skipping and not CLAIM_LINE.match(line):
            continue  # the introducing paragraph, up to the first claim line
        if CLAIM_LINE.match(line):
            if not noted:
                out.append("(The file's claim lines, checked by tests/test_scenario_claims.py, "
                           "are left out here.)")
                noted = True
            skipping = False
            continue
        skipping = False
        out.append(line)
    while out and not out[-1].strip():
        out.pop()
    return out


def body(text):
    """The YAML after the header comment."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if not line.startswith("#")), len(lines))
    return "\n".join(lines[start:]).strip("\n") + "\n"


def source_key(path):
    """A hash of the scenario file and of every source file of the package."""
    digest = hashlib.sha256(path.read_bytes())
    for src in sorted((ROOT / "sc_casadi").rglob("*.py")):
        digest.update(src.relative_to(ROOT).as_posix().encode())
        digest.update(src.read_bytes())
    return digest.hexdigest()


def run(path, key):
    """Run ``path`` through the command line into its run folder (unless a run with the same
    key is kept): ``(exit status, printed summary, plot files)``."""
    out = RUNS / path.stem
    stamp = out / "key"
    if not (stamp.exists() and stamp.read_text() == key):
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(
            [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
        proc = subprocess.run([sys.executable, "-m", "sc_casadi", "run", str(path),
                               "--out", str(out / "results")],
                              capture_output=True, text=True, env=env, cwd=ROOT)
        (out / "stdout.txt").write_text(proc.stdout)
        (out / "stderr.txt").write_text(proc.stderr)
        (out / "status").write_text(str(proc.returncode))
        stamp.write_text(key)
    status = int((out / "status").read_text())
    printed = (out / "stdout.txt").read_text()
    if status:
        printed += (out / "stderr.txt").read_text()
    plots = sorted((out / "results").glob("*.png")) if (out / "results").exists() else []
    return status, printed, plots


def summary_text(printed, results):
    """The printed summary with the run folder written as the default ``results/<name>``."""
    return printed.replace(str(results) + os.sep, "").replace(str(results), ".")


def title(path, text):
    description = str((yaml.safe_load(text) or {}).get("description") or "").strip()
    return f"{path.stem}: {description}" if description else path.stem


def page(path, status, printed, plots):
    """The Markdown page of one scenario."""
    text = path.read_text(encoding="utf-8")
    name = path.stem
    heading = title(path, text)
    lines = [f"# {heading}", "",
             f"`scenarios/{path.name}`, run at build time with",
             "", "```sh", f"sc-casadi run scenarios/{path.name}", "```", "",
             "## What it shows", "", "The file's header comment:", "",
             "```text", *shown_header(header(text)), "```", "",
             "## The scenario", "", "```yaml", body(text).rstrip("\n"), "```", "",
             "## What `sc-casadi run` prints", "",
             f"Exit status {status}.", "",
             "```text", summary_text(printed, RUNS / name / "results").rstrip("\n"), "```",
             ""]
    if plots:
        lines += ["## Plots", ""]
        for plot in plots:
            target = PAGES / name / plot.name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(plot, target)
            lines += [f"### {plot.name}", "", f"![{name}: {plot.stem}]({name}/{plot.name})", ""]
    return "\n".join(lines)


def index(paths):
    lines = ["# Gallery of the shipped scenarios", "",
             "One page per file of `scenarios/`, generated when the site is built: each file "
             "runs through `sc-casadi run`, and its page shows the file's comment, its YAML, "
             "the summary the command prints and the plots it writes. The table of what each "
             "file shows and the numbers it checks is in "
             "[the scenario format](../scenario-format.md#shipped-scenarios).", "",
             "```{toctree}", ":maxdepth: 1", "", *[p.stem for p in paths], "```", ""]
    return "\n".join(lines)


def generate(app):
    paths = sorted(SCENARIOS.glob("*.yaml"))
    if PAGES.exists():
        shutil.rmtree(PAGES)
    PAGES.mkdir(parents=True)
    RUNS.mkdir(parents=True, exist_ok=True)
    LOG.info(f"scenario gallery: running {len(paths)} scenarios ({WORKERS} at a time)")
    with ThreadPoolExecutor(WORKERS) as pool:
        done = list(pool.map(lambda p: run(p, source_key(p)), paths))
    for path, (status, printed, plots) in zip(paths, done):
        if status:
            LOG.warning(f"scenario gallery: sc-casadi run scenarios/{path.name} exited with "
                        f"status {status}:\n{printed}")
        if not plots and status == 0:
            LOG.info(f"scenario gallery: {path.name} writes no plots")
        (PAGES / f"{path.stem}.md").write_text(page(path, status, printed, plots),
                                               encoding="utf-8")
    (PAGES / "index.md").write_text(index(paths), encoding="utf-8")


BENCH = ROOT / "benchmarks" / "results"
BENCH_PAGES = DOCS / "benchmarks"


def copy_benchmarks(app):
    """The benchmark results (tables, plots) copied into the site's sources, so the
    performance page includes summary.md and its links to each study resolve."""
    if BENCH_PAGES.exists():
        shutil.rmtree(BENCH_PAGES)
    BENCH_PAGES.mkdir()
    for path in sorted(BENCH.glob("*")):
        if path.suffix in (".png", ".json"):
            shutil.copyfile(path, BENCH_PAGES / path.name)
        elif path.suffix == ".md":
            text = path.read_text(encoding="utf-8")
            # a plot is shown as an image; a link to a study's tables is its page
            text = re.sub(r"\[([^\]]+)\]\(([\w.-]+)\.png\)", r"`\1`", text)
            if path.name != "summary.md":
                plot = (f"![{path.stem}]({path.stem}.png)\n\n"
                        if path.with_suffix(".png").exists() else "")
                text = f"# Benchmark: {path.stem}\n\n{plot}" + text
            (BENCH_PAGES / path.name).write_text(text, encoding="utf-8")


def setup(app):
    app.connect("builder-inited", copy_benchmarks)
    app.connect("builder-inited", generate)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
