"""The one source of the version (read by pyproject.toml, the CLI and results.json)."""

__version__ = "0.1.0"
