"""Where a peak is reached at several points (a plateau, or equal stretches), ``at_s`` is
the first of them (:func:`~sc_casadi.model.flexure.first_peak`), whatever the round-off of
the answer: the single solve's stress, the batch runner's and the spatial summary alike."""

import numpy as np
import pytest

from sc_casadi import Flexure, SpatialFlexure
from sc_casadi.model.flexure import PEAK_TIE, first_peak
from sc_casadi.scenario.batchrun import peak_curvatures


def test_first_peak_takes_the_least_arc_length_among_values_equal_to_round_off():
    values = np.array([1.0, 3.0, 3.0 * (1 - 0.1 * PEAK_TIE), 3.0 * (1 + 1e-15), 2.0])
    s = np.array([0.0, 0.4, 0.1, 0.7, 0.9])
    assert first_peak(values, s) == (pytest.approx(3.0, rel=1e-14), 0.1)
    # A value below the tie is not the peak: the strict maximum stands where it is.
    strict = np.array([1.0, 3.0, 3.0 * (1 - 10 * PEAK_TIE), 2.0])
    assert first_peak(strict, [0.0, 0.4, 0.1, 0.9]) == (3.0, 0.4)


def test_first_peak_row_by_row():
    values = np.array([[2.0, 2.0, 1.0], [1.0, 2.0, 3.0]])
    top, at = first_peak(values, np.array([[0.5, 0.2, 0.0], [0.0, 0.5, 1.0]]))
    assert top.tolist() == [2.0, 3.0] and at.tolist() == [0.2, 1.0]


@pytest.mark.parametrize("seed", range(4))
def test_a_pure_moment_arc_peaks_at_its_root_whatever_the_round_off(seed):
    # Under an end moment the curvature is constant (q = (M L / EI, 0, 0)): every candidate
    # ties. Noise of round-off size in the higher terms must not move at_s off s = 0.
    flex = Flexure("beam", length=2.0, EI=1.0, n=4)
    rng = np.random.default_rng(seed)
    q = np.array([1.3, 0.0, 0.0, 0.0]) + 1e-16 * rng.standard_normal(4)
    kappa, at = flex.peak_curvature(q)
    assert kappa == pytest.approx(1.3 / 2.0, rel=1e-12) and at == 0.0
    batch_kappa, batch_at = peak_curvatures(flex, q[None, :])
    assert batch_kappa[0] == pytest.approx(kappa, rel=1e-15) and batch_at[0] == 0.0


def test_equal_stretches_of_a_split_strip_peak_at_the_first_stretch():
    # Four stretches with the same series (a strip between equally spaced guides): their
    # interior peaks tie; the first stretch's is reported, single and batch.
    flex = Flexure("strip", length=0.08, EI=1.0, n=3, splits=(0.02, 0.04, 0.06))
    piece = np.array([1.0, 0.0, -0.2])  # |kappa| largest at the stretch's middle
    rng = np.random.default_rng(1)
    q = np.tile(piece, 4) * (1 + 1e-15 * rng.standard_normal(12))
    kappa, at = flex.peak_curvature(q)
    assert at == pytest.approx(0.01, abs=1e-12)
    batch_kappa, batch_at = peak_curvatures(flex, q[None, :])
    assert batch_at[0] == pytest.approx(0.01, abs=1e-12)
    assert batch_kappa[0] == pytest.approx(kappa, rel=1e-14)


def test_a_strict_peak_is_reported_where_it_is():
    # Curvature rising linearly to the tip: the peak at s = L, single and batch.
    flex = Flexure("beam", length=1.0, EI=1.0, n=3)
    q = np.array([0.5, 0.5, 0.0])  # kappa(xi) = 0.5 + 0.5 xi: 0 at the root, 1 at the tip
    assert flex.peak_curvature(q) == (pytest.approx(1.0), pytest.approx(1.0))
    assert peak_curvatures(flex, q[None, :])[1][0] == pytest.approx(1.0)


def test_a_spatial_arc_under_a_pure_moment_peaks_at_its_root():
    strip = SpatialFlexure("beam", 1.0, 1.0, 1.0, 1.0, n=3, E=1.0, G=0.4, width=0.1,
                           thickness=0.01)
    rng = np.random.default_rng(2)
    q = np.zeros(9)  # twist, y, z: three terms each
    q[6] = 0.7  # constant bending about z
    q += 1e-16 * rng.standard_normal(9)
    summary = strip.stress_summary(q)
    assert summary.at_s == 0.0 and summary.at_s_stress == 0.0
