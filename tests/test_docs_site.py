"""The documentation site: every public name is in the API reference, the scenario gallery's
plots can all be drawn, and (marked ``docs``, after the build) the built pages render in
headless Chromium with a title, a figure and no error box.

Build the site first: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``,
then ``python -m pytest -m docs``; the screenshots are kept in ``docs/_build/screenshots/``.
"""

import importlib
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.plots import plot_results

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
HTML = DOCS / "_build" / "html"
SHOTS = DOCS / "_build" / "screenshots"
PACKAGES = ("sc_casadi", "sc_casadi.scenario", "sc_casadi.cli")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def documented_names():
    """The dotted names the API reference's sources document (``.. autoX:: NAME``)."""
    text = "\n".join(p.read_text() for p in (DOCS / "api").glob("*.rst"))
    return set(re.findall(r"^\.\. auto(?:class|function|data|exception):: (\S+)$", text,
                          flags=re.M))


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_is_in_the_api_reference(package):
    names = {f"{package}.{n}" for n in importlib.import_module(package).__all__}
    missing = sorted(names - documented_names())
    assert not missing, f"add to docs/api/*.rst: {missing}"


def test_the_api_reference_documents_only_names_that_exist():
    for dotted in documented_names():
        module, name = dotted.rsplit(".", 1)
        assert hasattr(importlib.import_module(module), name), dotted


def test_every_tutorial_step_named_in_the_issue_has_a_script():
    steps = sorted(p.name for p in (DOCS / "tutorial_src").glob("step_*.py"))
    assert len(steps) == 7, steps
    for words in ("one_flexure", "two_link_finger", "stiffness_and_buckling",
                  "parallel_stage", "grasp", "stress_and_error", "design"):
        assert any(words in s for s in steps), words


def test_the_stiffness_plot_of_an_auto_n_scenario_draws_what_was_solved(tmp_path):
    """``n: auto`` raises a flexure's terms; the stiffness plot used to draw the chain as
    written and failed ("initial guess for 'strip' has 13 values"), which the gallery
    build surfaced on tendon-guided-strip.yaml."""
    # The shape of tendon-guided-strip.yaml (variants auto and n3, equilibrium then
    # stiffness) on a cantilever whose n = 3 misses the tolerance: the same plots in
    # a fifth of the time.
    scenario = parse_scenario("""
name: auto-n-stiffness
model:
  chain:
    - flexure: {name: strip, length: 1.0, EI: 1.0, n: auto}
  points:
    tip: {frame: strip}
loads:
  - force: {at: tip, value: [0.0, 20.0]}
analyses:
  - equilibrium: {}
  - stiffness: {at: tip}
variants:
  - name: auto
  - name: n3
    set:
      model.chain[0].flexure.n: 3
""")
    run = run_scenario(scenario)
    auto, n3 = run.results["variants"]
    assert auto["analyses"][0]["q"]["strip"] != n3["analyses"][0]["q"]["strip"]
    assert len(auto["analyses"][0]["q"]["strip"]) > 3  # n was raised
    files, problems = plot_results(scenario, run.results, tmp_path)
    assert not problems, problems
    assert "auto-02-stiffness.png" in files


# -- the built site in headless Chromium (marked docs: run after the build) ------------------

def _chromium(args, timeout=120):
    """Run headless Chromium (flags that keep it off the network) on a fresh profile."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    with tempfile.TemporaryDirectory() as profile:
        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
               *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def _page(relative):
    page = HTML / relative
    if not page.exists():
        pytest.skip(f"the site is not built ({page} is missing): run "
                    "python -m sphinx -W --keep-going -b html docs docs/_build/html")
    return page


@pytest.mark.docs
@pytest.mark.parametrize("relative, title, figures", [
    ("index.html", "sc_casadi", 0),
    ("gallery/two-link-finger.html", "two-link-finger", 1),
    ("tutorial/step_2_two_link_finger.html", "The two-link finger", 1),
])
def test_the_built_page_renders_with_its_title_a_figure_and_no_error_box(relative, title,
                                                                         figures):
    page = _page(relative)
    dom = _chromium(["--dump-dom", page.as_uri()])
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    m = re.search(r"<title>(.*?)</title>", html, flags=re.S)
    assert m and title in m[1], (m and m[1])
    assert re.search(r"<h1[^>]*>.*?" + re.escape(title.split(":")[0]), html, flags=re.S)
    # pydata-sphinx-theme's and docutils' error boxes, sphinx-gallery's failed-example box
    for box in ('class="admonition error"', 'class="system-message"', "sphx-glr-script-out\""
                " class=\"highlight-pytb", "Traceback (most recent call last)"):
        assert box not in html, f"{relative}: an error box ({box}) in the page"
    images = re.findall(r"<img [^>]*src=\"([^\"]+\.png)\"", html)
    assert len(images) >= figures, images
    for src in images:
        assert (page.parent / src).resolve().exists(), src
    SHOTS.mkdir(parents=True, exist_ok=True)
    shot = SHOTS / (relative.replace("/", "_").removesuffix(".html") + ".png")
    out = _chromium([f"--screenshot={shot}", "--window-size=1280,1600", page.as_uri()])
    assert out.returncode == 0 and shot.stat().st_size > 10_000, out.stderr[-2000:]


@pytest.mark.docs
def test_the_site_reads_offline_formulas_typeset_and_no_network_request(tmp_path):
    """No page loads a script or stylesheet from the network (MathJax is bundled in
    _static/mathjax), and theory.html, opened with every host name unresolvable, typesets
    its formulas with no request but to files."""
    page = _page("theory.html")
    remote = re.compile(r"<(?:script|link)\b[^>]*\b(?:src|href)=\"((?:https?:)?//[^\"]+)\"")
    for html in sorted(HTML.rglob("*.html")):
        found = remote.findall(html.read_text(encoding="utf-8"))
        assert not found, f"{html.relative_to(HTML)} loads {found[:3]} from the network"
    assert (HTML / "_static" / "mathjax" / "tex-chtml.js").exists()
    log = tmp_path / "net-log.json"
    dom = _chromium([f"--log-net-log={log}", "--host-resolver-rules=MAP * ~NOTFOUND",
                     "--virtual-time-budget=20000", "--dump-dom", page.as_uri()])
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert "<mjx-container" in dom.stdout, "the formulas were not typeset"
    # The browser's own service calls (update checks, accounts: hosts under google.com,
    # googleapis.com, gvt1.com but web fonts) are not the page's; any other URL that is not
    # a file is a request the page made.
    urls = set(re.findall(r'"url":"([^"]+)"', log.read_text(encoding="utf-8",
                                                            errors="replace")))
    network = sorted(u for u in urls if not u.startswith(("file:", "data:", "blob:",
                                                          "chrome", "about:"))
                     and not _browser_service(u))
    assert not network, f"requests to the network: {network[:5]}"


def _browser_service(url):
    host = re.sub(r"^[a-z]+://", "", url).split("/")[0].split(":")[0]
    return (host.endswith((".google.com", ".googleapis.com", ".gvt1.com"))
            and not host.startswith("fonts."))
