"""Analyses on top of the solver layer: equilibrium, stiffness, buckling."""
