"""The solver layer: formulations (nested, sparse, constrained), the one verification verdict,
the load path and the compiled batch kernel. Imports only the model layer."""
