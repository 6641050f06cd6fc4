"""The contact figure (sc_casadi/plotting/contact.py) draws the whole mechanism: every
element at its solved pose (flexures, links, pins; the contacted strips from their samples),
the surfaces and the contact forces."""

import functools

import numpy as np

from sc_casadi.model.links import Pin
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.analyses import kind

MIXED = """name: mixed
model:
  chain:
    - flexure: {name: root, length: 0.5, EI: 1.0, n: 3}
    - link: {name: arm, length: 0.2}
    - pin: {name: joint, stiffness: 5.0}
    - flexure: {name: beam, length: 1.0, EI: 1.0, n: 6}
  points: {tip: {frame: beam}}
  contacts:
    - name: stop
      flexure: beam
      half_plane: {through: [0.0, -0.3], normal: [0.0, 1.0]}
loads:
  - force: {at: tip, value: [0.0, -3.0]}
analyses:
  - equilibrium: {}
accuracy: {estimate: false}
"""


@functools.cache
def figure():
    sc = parse_scenario(MIXED)
    entry = run_scenario(sc).results["analyses"][0]
    assert entry["converged"] and entry["contacts"]["stop"]["active"]
    (make, *_) = kind("equilibrium").plots(sc, entry, "mixed")
    return sc, entry, make()


def test_the_contact_figure_draws_every_element_from_its_proximal_to_its_distal_frame():
    sc, entry, fig = figure()
    ax = fig.axes[0]
    lines = [np.column_stack(ln.get_data()).astype(float) for ln in ax.get_lines()
             if len(ln.get_xdata())]
    frames = {"base": (0.0, 0.0), **{n: (f["x"], f["y"]) for n, f in entry["frames"].items()}}
    proximal = sc.chain.proximal_frames()
    drawn = []
    for k, e in enumerate(sc.chain.elements):
        a, b = np.array(frames[proximal[k]]), np.array(frames[e.name])
        if isinstance(e, Pin):  # a ring at the joint
            hit = any(xy.shape[0] == 1 and np.allclose(xy[0], a, atol=1e-12) for xy in lines)
        else:  # a line from its proximal frame to its own (distal) frame
            hit = any(xy.shape[0] > 1 and np.allclose(xy[0], a, atol=1e-9)
                      and np.allclose(xy[-1], b, atol=1e-9) for xy in lines)
        if hit:
            drawn.append(e.name)
    assert drawn == [e.name for e in sc.chain.elements]


def test_the_contact_figure_draws_the_surface_and_the_contact_force_with_its_magnitude():
    _, entry, fig = figure()
    ax = fig.axes[0]
    (force,) = [f for f in entry["contacts"]["stop"]["forces"] if f["kind"] == "concentrated"]
    labels = [t.get_text() for t in ax.texts]
    assert f"{np.hypot(*force['force']):.3g} N" in labels
    assert len(ax.patches) >= 2  # the half-plane's fill and the force's arrow
    assert "tip" in labels
