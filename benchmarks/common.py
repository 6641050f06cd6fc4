"""Shared helpers of the benchmark studies: machine facts, timing, tables, fits, output.

Speed numbers are only ever compared within one run on one machine: every study reports
medians over repeats (after a warm-up) and ratios, and names the machine it ran on.
"""

import contextlib
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path

import _pin_threads
import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results"


# -- the machine --------------------------------------------------------------------------
def _cpu_model():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _load_average():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def machine():
    """What the numbers were measured on (JSON-ready)."""
    import casadi
    import scipy

    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "load_average": _load_average(),
        "blas_threads": _pin_threads.setting(),
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }


def machine_line(m=None):
    m = m or machine()
    return (f"{m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, "
            f"casadi {m['casadi']}, numpy {m['numpy']}, scipy {m['scipy']}; "
            f"BLAS threads {m['blas_threads'].get('OPENBLAS_NUM_THREADS') or 'default'}; "
            f"load average at start {m['load_average']}")


# -- timing -------------------------------------------------------------------------------
@contextlib.contextmanager
def sweeps_in_order():
    """Within the block every ``BatchSolver.sweep`` runs in one segment, its cases in order
    (no backend in ``solve.batch.SEGMENT_MIN_CASES``): what a study compares segments
    against, or counts a case's work on."""
    from sc_casadi.solve import batch

    saved, batch.SEGMENT_MIN_CASES = batch.SEGMENT_MIN_CASES, {}
    try:
        yield
    finally:
        batch.SEGMENT_MIN_CASES = saved


def timed(fn, *args, **kwargs):
    """``(seconds, result)`` of one call."""
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t0, out


# Timed single solves alternate between the loads and the loads times (1 + NUDGE): the
# solver remembers the measures of its last answer (the verification and the result share
# them), so a call that repeated the last one's loads exactly would skip that evaluation,
# which no loop over changing loads does.
NUDGE = 1e-12


def alternating(loads):
    """A zero-argument callable giving ``loads`` and ``loads`` scaled by ``1 + NUDGE`` in
    turn (see ``NUDGE``)."""
    from sc_casadi.model.loads import load_values, with_values

    pair = (tuple(loads), tuple(with_values(loads, load_values(loads) * (1.0 + NUDGE))))
    state = [0]

    def next_loads():
        state[0] ^= 1
        return pair[state[0]]

    return next_loads


def repeat(fn, repeats=5, warmup=1):
    """Median wall time of ``fn()`` over ``repeats`` calls after ``warmup`` calls.

    Returns ``(median seconds, list of all timed seconds, last result)``.
    """
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    for _ in range(max(1, repeats)):
        dt, out = timed(fn)
        times.append(dt)
    return statistics.median(times), times, out


# -- numbers ------------------------------------------------------------------------------
def fmt_time(t):
    """Seconds as a short human string (ns .. s)."""
    if t is None or not math.isfinite(t):
        return "n/a"
    if t < 1e-6:
        return f"{t * 1e9:.3g} ns"
    if t < 1e-3:
        return f"{t * 1e6:.3g} us"
    if t < 1.0:
        return f"{t * 1e3:.3g} ms"
    return f"{t:.3g} s"


def fmt_num(x, digits=3):
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    if not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}g}" if 1e-3 <= abs(x) < 1e5 else f"{x:.{digits - 1}e}"


def loglog_slope(xs, ys):
    """Least-squares exponent ``b`` of ``y ~ a x^b`` (None for fewer than two points)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys)
           if x and y and x > 0 and y > 0 and math.isfinite(y)]
    if len(pts) < 2:
        return None
    lx, ly = np.array(pts).T
    return float(np.polyfit(lx, ly, 1)[0])


def time_to_accuracy(curve, target, extrapolate=True):
    """Time at which a work-precision curve first reaches ``error <= target``.

    ``curve`` is a list of ``(time, error)``. The curve is reduced to its lower envelope
    (time ascending, only points that improve on every cheaper one) and interpolated
    linearly in log-log between the two points that straddle ``target``.

    Returns ``(time, how)`` with ``how`` one of ``"interpolated"``, ``"at or below the
    cheapest point"`` (the cheapest point is already accurate enough: the time is an upper
    bound), ``"extrapolated"`` (beyond the most accurate point, along the last segment; only
    if ``extrapolate``), or ``(None, "not reached")``.
    """
    pts = sorted((t, e) for t, e in curve if t and e and t > 0 and e > 0)
    env = []
    for t, e in pts:
        if not env or e < env[-1][1]:
            env.append((t, e))
    if not env:
        return None, "not reached"
    if env[0][1] <= target:
        return env[0][0], "at or below the cheapest point"
    for (t0, e0), (t1, e1) in zip(env, env[1:]):
        if e1 <= target:
            w = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))), "interpolated"
    if extrapolate and len(env) >= 2:
        (t0, e0), (t1, e1) = env[-2], env[-1]
        if e1 < e0 and t1 > t0:
            slope = (math.log(t1) - math.log(t0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t1) + slope * (math.log(target) - math.log(e1))), \
                "extrapolated"
    return None, "not reached"


# -- tables -------------------------------------------------------------------------------
class Table:
    """A titled table that prints as Markdown and serialises to JSON."""

    def __init__(self, title, headers, rows=None, notes=()):
        self.title, self.headers = title, list(headers)
        self.rows = [list(r) for r in (rows or [])]
        self.notes = list(notes)

    def add(self, *row):
        self.rows.append(list(row))

    def markdown(self):
        cells = [[str(c) for c in r] for r in self.rows]
        lines = [f"### {self.title}", "",
                 "| " + " | ".join(self.headers) + " |",
                 "| " + " | ".join("---" for _ in self.headers) + " |"]
        lines += ["| " + " | ".join(r) + " |" for r in cells]
        if self.notes:
            lines.append("")
            lines += [f"- {n}" for n in self.notes]
        return "\n".join(lines) + "\n"

    def as_dict(self):
        return {"title": self.title, "headers": self.headers,
                "rows": [[str(c) for c in r] for r in self.rows], "notes": self.notes}


class Study:
    """The outcome of one study: tables, raw data, headline facts and plot files."""

    def __init__(self, name, title):
        self.name, self.title = name, title
        self.tables, self.data, self.headlines, self.plots = [], {}, [], []
        self.machine = machine()
        self.wall_time = None

    def table(self, *args, **kwargs):
        t = Table(*args, **kwargs)
        self.tables.append(t)
        return t

    def markdown(self):
        parts = [f"## {self.title}", "", f"Machine: {machine_line(self.machine)}.", ""]
        if self.wall_time is not None:
            parts += [f"Study wall time: {self.wall_time:.1f} s.", ""]
        if self.headlines:
            parts += ["Headlines:", ""] + [f"- {h}" for h in self.headlines] + [""]
        parts += [t.markdown() for t in self.tables]
        for p in self.plots:
            parts.append(f"![{self.name}]({Path(p).name})\n")
        return "\n".join(parts)

    def as_dict(self):
        return {"study": self.name, "title": self.title, "machine": self.machine,
                "wall_time": self.wall_time, "headlines": self.headlines,
                "tables": [t.as_dict() for t in self.tables], "data": self.data,
                "plots": [Path(p).name for p in self.plots]}

    def print(self):
        print(self.markdown(), flush=True)

    def write(self, out):
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / f"{self.name}.md").write_text(self.markdown())
        (out / f"{self.name}.json").write_text(
            json.dumps(self.as_dict(), indent=2, default=_json_default) + "\n")


def _json_default(x):
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating,)):
        return float(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def study_main(run, argv=None, description=""):
    """Command line of one study module: ``--quick`` and ``--out DIR``."""
    import argparse

    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--quick", action="store_true", help="tiny sizes (smoke run)")
    ap.add_argument("--out", help="write <study>.md/.json/.png here (default: results/ in "
                    "full mode, nothing in --quick mode)")
    args = ap.parse_args(argv)
    out = args.out or (None if args.quick else str(RESULTS))
    t0 = time.perf_counter()
    study = run(quick=args.quick, out=out)
    study.wall_time = time.perf_counter() - t0
    study.print()
    if out:
        study.write(out)
    return study


def plot_path(out, name):
    """Where a study saves a plot (None when nothing is written)."""
    if not out:
        return None
    Path(out).mkdir(parents=True, exist_ok=True)
    return Path(out) / name


def save_plot(study, fig, path):
    """Lay out, write and close ``fig``; record ``path`` among the study's plots."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    study.plots.append(path)


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
