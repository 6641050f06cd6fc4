r"""
2. The two-link finger
======================

A finger is a :class:`~sc_casadi.Chain` from the base: flexures and rigid
:class:`~sc_casadi.Link` s composed as planar (SE(2)) transforms, each element's name naming
the frame at its far end. Points are fixed in frames; a :class:`~sc_casadi.Tendon` routed
through points pulls with the same tension at each, and its potential is
:math:`-T\,\ell(q)` with :math:`\ell` the routed length. Equilibrium is the minimum of the
total potential :math:`V(q) = U(q) - W(q)`, found by IPOPT with exact derivatives, loaded
from rest in adaptive steps, and verified (gradient, Hessian eigenvalues).
"""

import matplotlib.pyplot as plt

from sc_casadi import Chain, Flexure, Force, Link, Point, Pose, Tendon, solve_equilibrium

finger = Chain(
    [Flexure("proximal", length=0.012, EI=1.0e-3, n=3),
     Link("proximal_link", length=0.045),
     Flexure.from_section("distal", length=0.010, E=2.0e9, width=0.01, thickness=0.00085),
     Link("distal_link", length=0.030)],
    points={"pad": Point("distal", (0.015, 0.005)),
            "t0": Point("base", (-0.005, 0.005)), "t1": Point("proximal", (0.0, 0.005)),
            "t2": Point("proximal", (0.045, 0.005)), "t3": Point("distal", (0.0, 0.005)),
            "t4": Point("distal", (0.022, 0.005))},
    base=Pose.from_deg(0.0, 0.0, 90.0),
)
loads = [Tendon(10.0, ["t0", "t1", "t2", "t3", "t4"]), Force("pad", (0.5, 0.0))]

eq = solve_equilibrium(finger, loads)
assert eq.converged and eq.stable, eq.message
print(eq.points["pad"])
print("coordinates:", {name: q.round(4).tolist() for name, q in eq.q.items()})
print("smallest eigenvalue of the tangent stiffness:", eq.eigenvalues[0])

# %%
# The same finger with 16 rigid segments per flexure (``model="discrete"``, the paper's
# reference model) lands within a tenth of a per cent of the finger's length.
discrete = Chain([Flexure("proximal", length=0.012, EI=1.0e-3, model="discrete"),
                  Link("proximal_link", length=0.045),
                  Flexure.from_section("distal", length=0.010, E=2.0e9, width=0.01,
                                       thickness=0.00085, model="discrete"),
                  Link("distal_link", length=0.030)],
                 points=finger.points, base=finger.base)
ref = solve_equilibrium(discrete, loads)
gap = ((eq.points["pad"].x - ref.points["pad"].x) ** 2
       + (eq.points["pad"].y - ref.points["pad"].y) ** 2) ** 0.5
print(f"pad: SC-3 against 16 links: {gap * 1e6:.1f} um = {100 * gap / 0.097:.3f} % of the finger")
assert gap / 0.097 < 1e-3

# %%
# The deformed finger (flexure centre lines from ``shapes``, links as straight lines
# between frames):
fig, ax = plt.subplots(figsize=(4, 5))
for name, shape in eq.shapes().items():
    ax.plot(shape["x"], shape["y"], lw=3, label=f"flexure {name}")
frames = ["proximal", "proximal_link", "distal", "distal_link"]
for a, b in (("proximal", "proximal_link"), ("distal", "distal_link")):
    ax.plot([eq.frames[a].x, eq.frames[b].x], [eq.frames[a].y, eq.frames[b].y], "k-", lw=5)
route = [eq.points[f"t{i}"] for i in range(5)]
ax.plot([p.x for p in route], [p.y for p in route], "r--", lw=1, label="tendon")
ax.plot(eq.points["pad"].x, eq.points["pad"].y, "ko", label="pad")
ax.set_aspect("equal")
ax.legend(fontsize=8)
ax.set_title("The finger under the tendon and the pad force")
