"""One definition of the scenario format: the schema, the defaults, the construction, the docs
and the results schema agree because they are generated from, or checked against, one source."""

import re
from pathlib import Path

import jsonschema
import pytest

from sc_casadi.analysis.buckling import buckled_guess, buckling_loads
from sc_casadi.analysis.buckling_path import buckling_path
from sc_casadi.analysis.equilibrium import solve_equilibrium, sweep_equilibrium
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.model.assembly import Chain, Point
from sc_casadi.model.flexure import Flexure
from sc_casadi.model.links import Link, Pin
from sc_casadi.model.loads import Force
from sc_casadi.scenario import docs, results_schema
from sc_casadi.scenario.docs import TABLES, render_docs
from sc_casadi.scenario.reference import DOC_TABLES, generated_names
from sc_casadi.scenario.results_schema import RESULTS_SCHEMA
from sc_casadi.scenario.schema import core_default, default, iter_keys

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "scenario-format.md"
BUILD = ROOT / "sc_casadi" / "scenario" / "build.py"


# -- the docs ------------------------------------------------------------------------------

def test_regenerating_the_docs_changes_nothing():
    # The key tables and the results.json example (a run of the interface example).
    text = DOCS.read_text(encoding="utf-8")
    assert render_docs(text, ROOT) == text, "run: python -m sc_casadi.scenario.docs --docs"


def test_every_generated_part_is_in_the_docs_once():
    names = generated_names(DOCS.read_text(encoding="utf-8"))
    readme = generated_names((DOCS.parents[1] / "README.md").read_text(encoding="utf-8"))
    assert sorted(names + readme) == sorted(TABLES)
    assert set(DOC_TABLES) < set(TABLES)


def test_every_docs_table_of_keys_is_generated():
    # A hand-written table of keys (of the scenario or of results.json) would drift again.
    text = DOCS.read_text(encoding="utf-8")
    outside = re.sub(r"<!-- BEGIN GENERATED: .*?<!-- END GENERATED: [a-z-]+ -->", "", text,
                     flags=re.S)
    headers = [line for line in outside.splitlines() if line.startswith("| key")]
    assert not headers, headers


def test_the_docs_command_checks_and_rewrites(tmp_path, capsys):
    stale = tmp_path / "format.md"
    stale.write_text("intro\n<!-- BEGIN GENERATED: pin -->\nold\n<!-- END GENERATED: pin -->\n")
    root = ["--root", str(ROOT)]
    assert docs.main(["--check", "--path", str(stale), *root]) == 1
    assert docs.main(["--docs", "--path", str(stale), *root]) == 0
    assert "`rest_angle_deg`" in stale.read_text()
    assert docs.main(["--check", "--path", str(stale), *root]) == 0
    assert docs.main(["--check", *root]) == 0
    capsys.readouterr()


def test_the_drifted_keys_are_in_their_tables():
    assert "`mass_per_length`" in DOC_TABLES["flexure"]()
    assert "`mass`" in DOC_TABLES["link"]() and "`com`" in DOC_TABLES["link"]()


# -- the defaults ----------------------------------------------------------------------------

@pytest.mark.parametrize("path, owner, name", [
    ("model.chain[].flexure.n", Flexure, "n"),
    ("model.chain[].flexure.segments", Flexure, "segments"),
    ("model.chain[].flexure.model", Flexure, "model"),
    ("model.chain[].flexure.mass_per_length", Flexure, "mass_per_length"),
    ("model.chain[].link.angle_deg", Link, "angle_deg"),
    ("model.chain[].link.mass", Link, "mass"),
    ("model.chain[].pin.stiffness", Pin, "stiffness"),
    ("model.chain[].pin.rest_angle_deg", Pin, "rest_angle_deg"),
    ("analyses[].equilibrium.perturbation.mode", buckled_guess, "mode"),
    ("analyses[].equilibrium.perturbation.amplitude", buckled_guess, "amplitude"),
    ("analyses[].buckling.path.num", buckling_path, "num"),
])
def test_schema_defaults_are_the_cores(path, owner, name):
    assert default(path) == core_default(owner, name)
    # ... and the description states the same number.
    desc = dict(iter_keys())[path]["description"]
    if not isinstance(default(path), str):
        assert f"Default {default(path)}" in desc, desc


def test_every_described_default_is_a_schema_default():
    for path, sub in iter_keys():
        if "default" in sub:
            assert default(path) == sub["default"]


def test_default_is_a_copy():
    default("analyses").append("changed")
    assert default("analyses") == [{"equilibrium": {}}]


def test_build_writes_no_literal_default():
    # A default written in build.py is a second definition: take it from schema.default().
    # An absent mapping ({}) means "every key at its default" and is not itself a default.
    text = BUILD.read_text(encoding="utf-8")
    literal = re.compile(r"""\.get\(\s*"[A-Za-z_]+"\s*,\s*(-?[0-9.]+|"[^"]*"|\[)""")
    assert not literal.findall(text), literal.findall(text)
    assert "0.2" not in text and ", 50" not in text


# -- results.json against the result classes ----------------------------------------------

# Keys of a results entry that scenario/run.py adds beside the result class's as_dict()
# (curve, equilibrium summary, path, an equilibrium's truncation estimate; a sweep's message,
# which SweepResult.as_dict() does not write although SweepResult.message exists; n: auto's
# flexures as solved, n_auto) or that as_dict() writes only when they apply.
ADDED_BY_RUN = {"sweep": {"curve", "message", "solve_path", "n_auto"},
                "stiffness": {"equilibrium"}, "buckling": {"path"},
                "equilibrium": {"accuracy", "shapes", "n_auto"}}
# Keys written only in some entries: null reasons, a model's reactions, and a failed solve's
# requested_load_factor and likely_cause (tests/test_diagnosis.py writes them), a contact
# model's contacts and layouts, its sweep's contact_path (tests/test_contact_sweep.py) and
# its stiffness's layout_held (tests/test_contact_stiffness.py).
CONDITIONAL = {"null_reasons", "reactions", "requested_load_factor", "likely_cause",
               "contacts", "layouts", "contact_path", "layout_held"}


@pytest.fixture(scope="module")
def results():
    beam = Chain([Flexure("beam", 1.0, 1.0, n=3)], points={"tip": Point("beam", (1.0, 0.0))})
    push = [Force("tip", (-1.0, 0.05))]
    lateral = [Force("tip", (0.0, 0.5))]
    return {
        "equilibrium": solve_equilibrium(beam, lateral),
        "sweep": sweep_equilibrium(beam, lateral, [0.0, 0.5, 1.0]),
        "stiffness": tangent_stiffness(solve_equilibrium(beam, lateral), at="tip"),
        "buckling": buckling_loads(beam, push, count=2),
        "buckling_path": buckling_path(beam, push, max_factor=3.0, num=6),
    }


def _entry_schema(kind):
    r = results_schema
    return {"equilibrium": r.EQUILIBRIUM_RESULT, "sweep": r.SWEEP_RESULT,
            "stiffness": r.STIFFNESS_RESULT, "buckling": r.BUCKLING_RESULT,
            "buckling_path": r.PATH_RESULT}[kind]


@pytest.mark.parametrize("kind", ["equilibrium", "sweep", "stiffness", "buckling",
                                  "buckling_path"])
def test_results_schema_lists_exactly_the_result_keys(results, kind):
    entry = _entry_schema(kind)
    keys = set(results[kind].as_dict())
    listed = set(entry["properties"])
    required = set(entry["required"])
    assert required <= keys, f"{kind}: required but not written: {required - keys}"
    assert keys <= listed, f"{kind}: written but not in the results schema: {keys - listed}"
    missing = listed - keys - ADDED_BY_RUN.get(kind, set()) - CONDITIONAL
    assert not missing, f"{kind}: in the results schema but never written: {missing}"


def test_conditional_keys_are_written_when_they_apply():
    chain = Chain([Link("arm", 1.0)], points={"tip": Point("arm", (1.0, 0.0))})
    data = solve_equilibrium(chain, []).as_dict()
    assert "null_reasons" in data  # no coordinates: no eigenvalue
    assert set(data) <= set(results_schema.EQUILIBRIUM_RESULT["properties"])


def test_result_classes_validate_against_their_entries(results):
    for kind, res in results.items():
        data = schema_ready(res.as_dict())
        jsonschema.validate(data, _entry_schema(kind))
    assert RESULTS_SCHEMA["properties"]["analyses"]["items"]["allOf"]


def schema_ready(value):
    """Non-finite floats as null, as results.json writes them."""
    if isinstance(value, dict):
        return {k: schema_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [schema_ready(v) for v in value]
    if isinstance(value, float) and value != value or value in (float("inf"), float("-inf")):
        return None
    return value


def test_the_readme_shows_the_finger_summary_as_the_command_prints_it():
    """The README's summary block is generated from a run of the shipped finger, so its
    numbers cannot go stale."""
    from sc_casadi.scenario import docs

    text = (ROOT / docs.README_PATH).read_text(encoding="utf-8")
    assert "finger-summary" in docs.generated_names(text)
    assert docs.render_docs(text, ROOT) == text, "run python -m sc_casadi.scenario.docs --docs"
    summary = docs.finger_summary(ROOT / docs.FINGER_PATH)
    assert "     proximal" in summary and "safety" in summary


def test_the_docs_command_outside_a_source_checkout_exits_2_naming_what_is_missing(
        monkeypatch, tmp_path, capsys):
    # An installed package has no docs or scenarios beside it: the command says so; the
    # tables themselves (scenario.reference) are rendered from the schemas alone.
    # The package never looks beside its own installation: an empty folder as the root (or
    # the current folder outside a checkout) has none of the files.
    assert docs.main(["--check", "--root", str(tmp_path)]) == 2
    monkeypatch.chdir(tmp_path)
    assert docs.main(["--check"]) == 2
    assert "source checkout" in capsys.readouterr().err
    assert "| `model.chain[].flexure.length` |" in DOC_TABLES["reference"]()
