r"""Bending strain and stress in the flexures of an assembly, from their exact curvature.

The smooth curvature model's curvature :math:`\kappa(s)` is its own unknown (a Legendre
series), so the surface strain and stress of an Euler-Bernoulli strip follow exactly:

.. math::

    \varepsilon(s) = c\,|\kappa(s)|, \qquad \sigma(s) = E\,c\,|\kappa(s)|,

with :math:`c` the outer-fibre distance (half the thickness of a rectangular section) and
:math:`E` Young's modulus; the safety factor is :math:`\sigma_{allow} / \sigma_{max}`. Strain
needs ``c``, stress ``E`` and ``c`` (:meth:`Flexure.from_section` sets both); without them
those entries are ``None``. The discrete and PRBM models report their equivalent curvature
(the moment over ``EI`` at their springs) with a note.

Examples
--------
A cantilever bent into an arc by a tip moment ``M`` carries the uniform stress
:math:`M c / I` (here ``M = 0.01`` N m on a 10 x 0.5 mm steel strip):

>>> import numpy as np
>>> from sc_casadi import Flexure
>>> from sc_casadi.model.stress import flexure_stress
>>> f = Flexure.from_section("strip", length=0.05, E=2e11, width=0.01, thickness=5e-4)
>>> q = np.array([0.01 * 0.05 / f.EI, 0.0, 0.0])   # the arc: q0 = M L / EI
>>> st = flexure_stress(f, q)
>>> I = 0.01 * 5e-4**3 / 12
>>> round(st.max_stress / (0.01 * 2.5e-4 / I), 12)
1.0
"""

from dataclasses import dataclass, field

import numpy as np

__all__ = ["FlexureStress", "flexure_stress", "flexure_stresses", "PROFILE_SAMPLES",
           "ALLOWABLE_RTOL", "section_stress"]

# Points of the sampled curvature profile along each flexure (ends included).
PROFILE_SAMPLES = 41
# A stress above the allowable by at most this share of it is equal to it to rounding, not
# over it: a design's active stress bound holds to the solver's tolerance
# (sc_casadi.analysis.design), and its optimum is not flagged for the last digits.
ALLOWABLE_RTOL = 1e-9


@dataclass(frozen=True)
class FlexureStress:
    """Curvature, strain and stress of one flexure in one configuration.

    Attributes
    ----------
    max_curvature : float
        :math:`\\max_s |\\kappa(s)|` (1/length), exact for the smooth curvature model.
    at_s : float
        Its arc length from the flexure's base.
    max_strain, max_stress : float or None
        :math:`c\\,|\\kappa|_{max}` and :math:`E c\\,|\\kappa|_{max}`; None without ``c``
        (strain) or ``E`` and ``c`` (stress).
    safety_factor : float or None
        ``allowable_stress / max_stress``; None without an allowable (or a stress).
    over_allowable : bool
        ``max_stress > allowable_stress * (1 + ALLOWABLE_RTOL)``: a stress equal to the
        allowable to rounding (:data:`ALLOWABLE_RTOL` = 1e-9 of it, as a designed flexure's
        active stress bound leaves it) is not over.
    s, curvature : ndarray
        The sampled profile: arc lengths and :math:`\\kappa(s)` there (signed).
    note : str
        Empty, or how an equivalent model's curvature is to be read.
    """

    name: str
    max_curvature: float
    at_s: float
    max_strain: float | None
    max_stress: float | None
    safety_factor: float | None
    over_allowable: bool
    s: np.ndarray = field(repr=False)
    curvature: np.ndarray = field(repr=False)
    note: str = ""

    @property
    def stress(self):
        """The sampled stress profile :math:`E c \\kappa(s)` (signed), or None."""
        if self.max_stress is None:
            return None
        return self.curvature * (self.max_stress / self.max_curvature
                                 if self.max_curvature > 0 else 0.0)

    def as_dict(self):
        """The ``flexures`` entry of results.json (see docs/scenario-format.md); ``note``
        says why a value is null or how an equivalent model's curvature is to be read."""
        out = {"max_curvature": self.max_curvature, "at_s": self.at_s,
               "max_strain": self.max_strain, "max_stress": self.max_stress,
               "safety_factor": self.safety_factor, "over_allowable": self.over_allowable}
        notes = [self.note] if self.note else []
        if self.max_strain is None:
            notes.append("no section: give E with width and thickness (or EI with E and c) "
                         "for strain and stress")
        elif self.max_stress is None:
            notes.append("no modulus: give E for the stress")
        if notes:
            out["note"] = "; ".join(notes)
        return out


def flexure_stress(flexure, q, samples=PROFILE_SAMPLES):
    """The :class:`FlexureStress` of ``flexure`` at its coordinates ``q``."""
    kmax, at_s = flexure.peak_curvature(q)
    s = np.linspace(0.0, flexure.length, samples)
    strain, stress, safety, over = section_stress(flexure, [kmax])
    return FlexureStress(
        name=flexure.name, max_curvature=kmax, at_s=at_s,
        max_strain=None if strain is None else strain[0],
        max_stress=None if stress is None else stress[0],
        safety_factor=None if safety is None else safety[0], over_allowable=over[0],
        s=s, curvature=flexure.curvature(q, s), note=flexure.curvature_note)


def section_stress(flexure, kmax):
    r"""``(strain, stress, safety_factor, over_allowable)`` lists for the peak curvatures
    ``kmax`` (one per case) of ``flexure``: :math:`\varepsilon = c\,|\kappa|_{max}`,
    :math:`\sigma = E\,\varepsilon`, :math:`\sigma_{allow}/\sigma` (None at zero stress)
    and :math:`\sigma > \sigma_{allow} (1 + \text{ALLOWABLE\_RTOL})`; a list is None where
    the section, the modulus or the allowable stress is not given."""
    kmax = [float(k) for k in kmax]
    c, modulus, allow = flexure.c, flexure.E, flexure.allowable_stress
    strain = None if c is None else [c * k for k in kmax]
    stress = None if strain is None or modulus is None else [modulus * e for e in strain]
    if allow is None or stress is None:
        return strain, stress, None, [False] * len(kmax)
    limit = allow * (1.0 + ALLOWABLE_RTOL)
    return (strain, stress, [allow / x if x > 0 else None for x in stress],
            [x > limit for x in stress])


def flexure_stresses(assembly, q_by_joint, samples=PROFILE_SAMPLES):
    """``{flexure name: FlexureStress}`` of every flexure of ``assembly`` (chain order); a
    spatial flexure gives its own (``stress_summary``: both bendings and the torsion)."""
    return {e.name: e.stress_summary(q_by_joint[e.name]) if hasattr(e, "stress_summary")
            else flexure_stress(e, q_by_joint[e.name], samples)
            for e in assembly.elements if e.kind == "flexure"}
