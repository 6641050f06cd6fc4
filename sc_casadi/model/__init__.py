"""The model layer: SE(2), the Legendre basis, elements, loads, constraints, assemblies and
the one symbolic builder. Imports nothing above it (only ``errors`` and ``cache``)."""
