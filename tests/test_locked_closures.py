"""A closure that locks an inextensible strip at its straight span (issue 25): the
constraints' Jacobian loses rank, the reactions are not determined (the solver reported
2.2e7 N for a 1e-3 N load with exit 0); the equilibrium is now a failure, exit 1, with a
message that names the cause."""

import json

import pytest

from sc_casadi.cli.main import main

LOCKED = """name: locked
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 2.0e9, width: 0.01, thickness: 0.001}
  points:
    tip: {frame: strip}
    held: {frame: strip, s: S}
    anchor: {frame: base, at: [S, 0.0]}
  closures:
    - {name: hold, between: [held, anchor], kind: KIND}
loads:
  - force: {at: tip, value: [0.0, 0.001]}
analyses:
  - equilibrium: {}
"""


@pytest.mark.parametrize(("s", "kind"), [("0.025", "pin"), ("0.05", "pin"),
                                         ("0.0125", "pin"), ("0.025", "slider")])
def test_a_closure_locking_a_strip_straight_fails_naming_the_cause(s, kind, tmp_path):
    path = tmp_path / "locked.yaml"
    path.write_text(LOCKED.replace("S", s).replace("KIND", kind))
    out = tmp_path / "o"
    code = main(["run", str(path), "--out", str(out), "--no-plots", "--quiet"])
    (entry,) = json.loads((out / "results.json").read_text())["analyses"]
    if kind == "slider":  # a slider along the strip's axis locks nothing: it holds y only
        assert code == 0 and entry["converged"]
        force = entry["reactions"]["hold"]["force"]
        assert abs(force[1]) < 1.0  # of the order of the load, not 1e7 N
        return
    assert code == 1
    assert not entry["converged"]
    assert "degenerate" in entry["message"] and "locks" in entry["message"]
