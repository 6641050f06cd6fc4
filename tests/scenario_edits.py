"""Helpers of the hostile-input tests: a scenario text edited in one place, and every error
its parse raises."""

import pytest

from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import parse_scenario


def errors_of(text):
    """The errors parse_scenario raises for ``text``: the first, then those riding along."""
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    return [info.value] + list(getattr(info.value, "more", []) or [])


def edited(text, old, new):
    """``text`` with its first ``old`` replaced by ``new`` (which must be there)."""
    out = text.replace(old, new, 1)
    assert out != text, old
    return out
