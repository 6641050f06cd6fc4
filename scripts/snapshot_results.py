"""Run every shipped scenario and keep its results.json, or compare two such snapshots.

A restructuring must leave every shipped scenario's results.json byte-identical:

    python scripts/snapshot_results.py save /tmp/before      # on the old commit
    python scripts/snapshot_results.py save /tmp/after       # on the new one
    python scripts/snapshot_results.py compare /tmp/before /tmp/after

``save`` runs ``python -m sc_casadi run FILE --no-plots`` for each file of ``scenarios/`` of
the checkout this script sits in (its own source on ``PYTHONPATH``), one folder per file.
``compare`` exits 1 and names the files that differ.
"""

import argparse
import filecmp
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def save(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    worst = 0
    for scenario in sorted((ROOT / "scenarios").glob("*.yaml")):
        target = out / scenario.stem
        done = subprocess.run(
            [sys.executable, "-m", "sc_casadi", "run", str(scenario), "--no-plots",
             "--out", str(target)], env=env, capture_output=True, text=True)
        print(f"{scenario.name}: exit {done.returncode}")
        worst = max(worst, done.returncode)
    return 0 if worst < 2 else worst


def compare(a, b):
    a, b = Path(a), Path(b)
    names = sorted({p.name for p in a.iterdir()} | {p.name for p in b.iterdir()})
    differ = []
    for name in names:
        fa, fb = a / name / "results.json", b / name / "results.json"
        if not (fa.exists() and fb.exists()) or not filecmp.cmp(fa, fb, shallow=False):
            differ.append(name)
    for name in names:
        print(f"{'DIFFERS' if name in differ else 'same   '} {name}")
    return 1 if differ else 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("save").add_argument("out")
    cmp_ = sub.add_parser("compare")
    cmp_.add_argument("a")
    cmp_.add_argument("b")
    args = parser.parse_args(argv)
    return save(args.out) if args.command == "save" else compare(args.a, args.b)


if __name__ == "__main__":
    raise SystemExit(main())
