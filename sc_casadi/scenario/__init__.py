"""Scenario files: the format, YAML loading with line numbers, variants, building, running and
results I/O."""
