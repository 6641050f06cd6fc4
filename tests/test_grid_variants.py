"""Grid variants (interface.md, "Grid variants"): the Cartesian product of lists of values for
key paths, each variant named from its values, with errors at the offending value's line."""

import pytest

from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import parse_scenario, run_scenario

BEAM = """name: g
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 1.0e-3]}}]
"""


def test_a_grid_runs_every_combination_with_the_last_key_fastest():
    sc = parse_scenario(BEAM + "variants:\n  grid:\n    model.chain[0].flexure.EI: [1.0, 2.0]\n"
                        "    model.chain[0].flexure.length: [1.0, 0.5, 2.0]\n")
    assert [v.name for v in sc.variants] == [
        "EI1.0-length1.0", "EI1.0-length0.5", "EI1.0-length2.0",
        "EI2.0-length1.0", "EI2.0-length0.5", "EI2.0-length2.0"]
    results = run_scenario(sc).results
    assert results["converged"]
    for v in results["variants"]:
        length = v["set"]["model.chain[0].flexure.length"]
        ei = v["set"]["model.chain[0].flexure.EI"]
        tip = v["analyses"][0]["points"]["tip"]
        # Small load: the linear beam's P L^3 / (3 EI).
        assert tip["y"] == pytest.approx(1e-3 * length**3 / (3 * ei), rel=1e-3)


def test_a_bad_grid_value_is_reported_at_its_own_line():
    text = BEAM + "variants:\n  grid:\n    model.chain[0].flexure.EI:\n      - 1.0\n      - -2.0\n"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, file="g.yaml")
    e = info.value
    assert e.path == "variants.grid.model.chain[0].flexure.EI[1]" and e.line == 10
    assert "must be greater than 0" in str(e)


@pytest.mark.parametrize("grid, fragment", [
    ("    model.chain[0].flexure.EI: 2.0\n", "expected a list"),
    ("    model.chain[0].flexure.EI: []\n", "needs at least 1 item"),
    ("    model.chain[9].flexure.EI: [1.0]\n", "model.chain[9]"),
])
def test_grids_that_cannot_be_variants_are_refused(grid, fragment):
    with pytest.raises(ScenarioError, match=None) as info:
        parse_scenario(BEAM + "variants:\n  grid:\n" + grid)
    assert fragment in str(info.value)


def test_a_grid_beyond_the_variant_limit_is_refused_before_building():
    values = ", ".join(str(1.0 + i) for i in range(40))
    text = (BEAM + f"variants:\n  grid:\n    model.chain[0].flexure.EI: [{values}]\n"
            f"    model.chain[0].flexure.length: [{values}]\n")
    with pytest.raises(ScenarioError, match="the grid makes 40 x 40 = 1,600 variants; at most"):
        parse_scenario(text)
