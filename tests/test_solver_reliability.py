"""Issue 15, the solver items: the stability verdict per coordinate (free and soft pins, any
units, stiff joints elsewhere), soft pins that solve and are not wound round, Ctrl-C that
stops a sweep, closures assembled by the first solve, and very long chains."""

import math
import os
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sc_casadi import Chain, Flexure, Force, Link, Pin, Point, solve_equilibrium
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.verify import EIGEN_TOL, coordinate_stiffness

ROOT = Path(__file__).resolve().parent.parent


def stiff_pin_link(ei=1e9, force=-1e-3, stiffness=0.0):
    chain = Chain([Flexure("f", length=1.0, EI=ei), Pin("p", stiffness=stiffness),
                   Link("l", length=1.0)], points={"tip": Point("l")})
    return chain, [Force("tip", (force, 0.0))]


def scaled_min_eigenvalue(chain, loads, q):
    """The smallest eigenvalue of D^-1/2 K D^-1/2 at q, computed here from the nested
    Hessian and each coordinate's yardstick (elastic diagonal, or the load's measure)."""
    problem = problem_for(chain, loads, formulation="nested")
    p, v = chain.parameters(), load_vector(loads)
    k, k_el, k_w = (np.array(a, dtype=float) for a in problem.stiffness(q, p, v))
    g_w = np.array(problem.gradient(q, p, v) - problem.gradient(q, p, 0 * v)).ravel()
    d = coordinate_stiffness(np.diag(k_el), np.hypot(g_w, np.diag(k_w)))
    s = 1.0 / np.sqrt(d)
    return float(np.linalg.eigvalsh(0.5 * (k + k.T) * s[:, None] * s[None, :])[0])


def load_vector(loads):
    from sc_casadi.model.loads import load_values

    return load_values(loads)


# -- item 1: the verdict per coordinate ------------------------------------------------------

@pytest.mark.parametrize("formulation", ["nested", "sparse"])
def test_a_free_pin_beside_a_stiff_flexure_is_not_left_on_the_unstable_straight_state(
        formulation):
    chain, loads = stiff_pin_link()
    res = solve_equilibrium(chain, loads, formulation=formulation)
    assert res.converged and res.stable
    # The compressed straight state is a saddle: the path leaves it, the link flips over.
    assert abs(abs(res.q["p"][0]) - math.pi) < 1e-6
    assert np.min(res.eigenvalues) > 0
    assert not any("neutrally" in e for e in res.events)


@pytest.mark.parametrize("force", [-1e-10, -1e-3, -1e3])
def test_the_straight_state_of_a_compressed_free_pin_is_unstable_whatever_the_load(force):
    chain = Chain([Pin("p"), Link("l", length=1.0)], points={"tip": Point("l")})
    loads = [Force("tip", (force, 0.0))]
    problem = problem_for(chain, loads)
    check = problem.verify(np.zeros(1), chain.parameters(), load_vector(loads),
                           chain.stiffness_scale())
    assert not check.stable and not check.neutral
    res = solve_equilibrium(chain, loads)
    assert res.converged and res.stable and abs(abs(res.q["p"][0]) - math.pi) < 1e-6


@pytest.mark.parametrize("unit", [1e-6, 1.0, 1e6])
def test_the_verdict_at_the_straight_state_does_not_change_with_units_or_a_stiff_joint(unit):
    for ei in (1.0, 1e9):
        chain, loads = stiff_pin_link(ei=ei * unit, force=-1e-3 * unit)
        problem = problem_for(chain, loads, formulation="nested")
        check = problem.verify(chain.rest(), chain.parameters(), load_vector(loads),
                               chain.stiffness_scale())
        assert not check.stable
        assert check.margin < -0.5  # of order one: the pin's own load, not EI, measures it


# -- item 2: soft pins ------------------------------------------------------------------------

@pytest.mark.parametrize("formulation", ["nested", "sparse"])
@pytest.mark.parametrize("stiffness", [0.0, 1e-320, 1e-12, 1e-6, 1e-4])
def test_a_soft_pin_under_a_tip_force_turns_a_quarter_turn(stiffness, formulation):
    chain = Chain([Pin("p", stiffness=stiffness), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 1.0))], formulation=formulation)
    assert res.converged and res.stable, res.message
    # the quarter turn, less the spring's share (k q = cos q), never a whole turn more
    assert abs(res.q["p"][0] - math.pi / 2) < 2 * stiffness + 1e-9
    assert res.energy < -1.0 + 1e-3


def test_a_free_pin_driven_round_by_a_moment_is_reported_as_failed():
    chain = Chain([Pin("p"), Link("l", length=1.0)])
    from sc_casadi import Moment

    res = solve_equilibrium(chain, [Moment("p", 1.0)], load_steps=1)
    assert not res.converged and "did not converge" in res.message


def test_a_free_pin_is_reported_wound_back():
    chain = Chain([Pin("p"), Link("l", length=1.0)], points={"tip": Point("l")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 1.0))],
                            initial={"p": [2 * math.pi + 1.0]})
    assert res.converged
    assert -math.pi < res.q["p"][0] <= math.pi
    assert abs(res.q["p"][0] - math.pi / 2) < 1e-9
    assert abs(res.points["tip"].y - 1.0) < 1e-12


# -- the property: verdict == sign of the scaled Hessian's smallest eigenvalue ----------------

ELEMENTS = st.sampled_from(["flexure", "free", "soft"])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kinds=st.lists(ELEMENTS, min_size=1, max_size=4),
       stiffness=st.lists(st.floats(-6, 9), min_size=4, max_size=4),
       unit=st.floats(-4, 4), direction=st.floats(0, 2 * math.pi),
       magnitude=st.floats(-3, 1), angles=st.lists(st.floats(-3, 3), min_size=4, max_size=4))
def test_the_verdict_is_the_sign_of_the_scaled_hessian(kinds, stiffness, unit, direction,
                                                       magnitude, angles):
    energy = 10.0 ** unit  # an energy unit: every stiffness and load scales with it
    elements = []
    for i, kind in enumerate(kinds):
        k = energy * 10.0 ** stiffness[i]
        if kind == "flexure":
            elements.append(Flexure(f"e{i}", length=0.3, EI=k, n=2))
        else:
            elements.append(Pin(f"e{i}", stiffness=0.0 if kind == "free" else k * 1e-6))
            elements.append(Link(f"l{i}", length=0.3))
    chain = Chain(elements, points={"tip": Point(elements[-1].name)})
    f = energy * 10.0 ** magnitude
    loads = [Force("tip", (f * math.cos(direction), f * math.sin(direction)))]
    problem = problem_for(chain, loads, formulation="nested")
    # any configuration: the verdict on stability does not need an equilibrium
    q = np.array([angles[i % 4] for i in range(chain.nq)])
    check = problem.verify(q, chain.parameters(), load_vector(loads), chain.stiffness_scale())
    smallest = scaled_min_eigenvalue(chain, loads, q)
    if abs(smallest) > 10 * EIGEN_TOL:
        assert check.stable == (smallest > 0)
    assert math.isclose(check.margin, smallest, rel_tol=1e-6, abs_tol=1e-9)


# -- item 5: Ctrl-C ---------------------------------------------------------------------------

LONG_SWEEP = {
    "name": "long-sweep",
    "model": {"chain": [{"flexure": {"name": f"f{i}", "length": 0.1, "EI": 1.0, "n": 4}}
                        for i in range(12)],
              "points": {"tip": {"frame": "f11"}}},
    "loads": [{"force": {"at": "tip", "value": [0.0, 1.0]}}],
    "analyses": [{"sweep": {"load_factor": {"from": 0.0, "to": 30.0, "num": 10000},
                            "point": "tip"}}],
}


def _read_all(fd, into, seen, marker):
    """Read ``fd`` (a terminal's master side) into the list ``into`` until the other side
    closes; set the event ``seen`` once ``marker`` has been read."""
    while True:
        try:
            data = os.read(fd, 4096)
        except OSError:  # EIO: the process and its terminal are gone
            break
        if not data:
            break
        into.append(data)
        if marker in b"".join(into):
            seen.set()


@pytest.mark.slow  # a subprocess sweep, interrupted once its progress bar is up
@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")
def test_ctrl_c_stops_a_long_sweep_within_a_second_and_writes_nothing(tmp_path):
    """Stderr on a terminal, so the run shows the sweep's progress bar ("sweep:", tqdm's
    line, drawn as the sweep starts); Ctrl-C once it is up, however long the model took to
    build on this machine (a fixed wait of 6 s could land before it), the run still going
    (its 10,000 cases take minutes)."""
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(LONG_SWEEP, sort_keys=False))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    import fcntl  # POSIX only
    import termios

    master, terminal = os.openpty()
    # a terminal of 80 columns: tqdm draws nothing on one of none (a fresh pty's size)
    fcntl.ioctl(terminal, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "sc_casadi", "run", str(path), "--no-plots", "--out", str(out)],
        env=env, stdout=subprocess.PIPE, stderr=terminal, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    os.close(terminal)
    chunks, started = [], threading.Event()
    reader = threading.Thread(target=_read_all, args=(master, chunks, started, b"sweep:"),
                              daemon=True)
    reader.start()
    try:
        # generous: the model and its problem are built first (seconds; more when loaded)
        assert started.wait(timeout=900), b"".join(chunks).decode(errors="replace")
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        proc.communicate(timeout=30)
        waited = time.monotonic() - start
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        reader.join(timeout=10)
        os.close(master)
    err = b"".join(chunks).decode(errors="replace")
    assert proc.returncode == 130, err
    assert waited < 1.0
    assert "interrupted" in err
    assert not (out / "results.json").exists()
    assert not any(out.glob("*.tmp*")) if out.exists() else True


# -- item 7: a closure open at rest -------------------------------------------------------------

OPEN_LOOP = {
    "name": "open-loop",
    "model": {
        "chain": [{"pin": {"name": "p1", "stiffness": 1.0}},
                  {"link": {"name": "l1", "length": 1.0}},
                  {"pin": {"name": "p2", "stiffness": 1.0}},
                  {"link": {"name": "l2", "length": 1.0}}],
        # the anchor on the line of the straight chain, short of its tip: the loop must fold
        "branches": [{"name": "ground", "base": {"x": 1.5, "y": 0.0},
                      "chain": [{"pin": {"name": "p3", "stiffness": 1.0}}]}],
        "points": {"tip": {"frame": "l2"}, "anchor": {"frame": "p3"}},
        "closures": [{"name": "c", "between": ["tip", "anchor"], "kind": "pin"}],
    },
    "loads": [{"moment": {"frame": "l1", "value": 0.1}}],
    "analyses": [{"equilibrium": {}}],
}


def test_a_closure_open_at_rest_is_assembled_by_the_first_solve(tmp_path):
    import json

    from sc_casadi.cli import main

    path = tmp_path / "open.yaml"
    path.write_text(yaml.safe_dump(OPEN_LOOP, sort_keys=False))
    assert main(["run", str(path), "--no-plots", "--out", str(tmp_path / "o")]) == 0
    data = json.loads((tmp_path / "o" / "results.json").read_text())
    entry = data["variants"][0]["analyses"][0] if "variants" in data else data["analyses"][0]
    assert entry["converged"] and entry["stable"]
    tip = entry["points"]["tip"]
    assert abs(tip["x"] - 1.5) < 1e-8 and abs(tip["y"]) < 1e-8
    assert any("assembled the loop" in e for e in entry["events"])


# -- item 10: very long chains ----------------------------------------------------------------

def test_the_banded_newton_polish_brings_a_long_chain_back_to_balance():
    # Above the dense check (300 coordinates) the sparse formulation finishes an answer that
    # IPOPT's absolute tolerance leaves short (a chain of 20,000 flexures) by Newton steps on
    # the banded KKT system: here an answer disturbed by 1e-7 rad comes back to round-off.
    n = 400
    chain = Chain([Flexure(f"f{i}", length=1.0 / n, EI=1.0) for i in range(n)],
                  points={"tip": Point(f"f{n - 1}")})
    loads = [Force("tip", (0.0, 1.0))]
    res = solve_equilibrium(chain, loads)
    assert res.converged and res.stable
    problem = problem_for(chain, loads)
    assert problem.sparse and chain.nq > 300
    p, v, s = chain.parameters(), load_vector(loads), chain.stiffness_scale()
    q = res.q_vector + 1e-7 * np.random.default_rng(1).standard_normal(chain.nq)
    assert problem.relative_gradient(q, p, v, s) > 1e-7
    assert problem.relative_gradient(problem.polish_answer(q, p, v, s), p, v, s) < 1e-12


@pytest.mark.slow  # builds 20,001 elements twice (7 s)
def test_a_chain_beyond_the_measured_limit_is_refused_with_the_limit_and_the_fix(tmp_path):
    from sc_casadi.errors import ModelError
    from sc_casadi.model.assembly import MAX_ELEMENTS

    flexures = [Flexure(f"f{i}", length=1.0, EI=1.0) for i in range(MAX_ELEMENTS + 1)]
    with pytest.raises(ModelError, match=f"at most {MAX_ELEMENTS}.*fewer, longer flexures"):
        Chain(flexures)
    # the scenario format refuses it at validation, before any build (exit 2)
    from sc_casadi.cli import main

    doc = {"name": "too-long",
           "model": {"chain": [{"link": {"name": f"l{i}", "length": 1.0}}
                               for i in range(MAX_ELEMENTS + 1)]},
           "loads": [], "analyses": [{"equilibrium": {}}]}
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    assert main(["validate", str(path)]) == 2


@pytest.mark.slow
def test_a_chain_of_5000_flexures_solves():
    n = 5000
    chain = Chain([Flexure(f"f{i}", length=1.0 / n, EI=1.0) for i in range(n)],
                  points={"tip": Point(f"f{n - 1}")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 1.0))])
    assert res.converged and res.stable
    assert abs(res.points["tip"].y - 0.301721) < 1e-6
