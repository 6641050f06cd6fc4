"""``python -m sc_casadi``: the same as the ``sc-casadi`` command."""

from .cli import main

raise SystemExit(main())
