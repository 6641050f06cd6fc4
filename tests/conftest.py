"""Shared fixtures: unit cantilevers in the paper's nondimensional form (L = 1, EI = 1)."""

import pytest

from sc_casadi import Chain, Flexure, Point


def cantilever(n=3, model="smooth_curvature", segments=16, length=1.0, EI=1.0):
    """A clamped-free flexure with a point ``tip`` at its tip."""
    beam = Flexure("beam", length=length, EI=EI, n=n, model=model, segments=segments)
    return Chain([beam], points={"tip": Point("beam", (0.0, 0.0))})


@pytest.fixture
def unit_cantilever():
    return cantilever
