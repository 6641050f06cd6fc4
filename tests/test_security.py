"""The security model of docs/security.md: the compile cache loads only libraries it wrote
itself into a folder only this user can write (a planted or swapped library never runs: the
function is compiled anew and answers right), and user text that reaches generated C or
YAML cannot change what the file means."""

import json
import os
import re
import shutil
import stat
import subprocess
import sys
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from sc_casadi.solve.compile import (
    LAYOUT,
    CacheWarning,
    cache_dir,
    compile_function,
    find_compiler,
    folder_problem,
    library_path,
)

ROOT = Path(__file__).resolve().parents[1]
needs_c_compiler = pytest.mark.skipif(find_compiler() is None,
                                      reason="no C compiler ($CC, cc, gcc or clang)")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SC_CASADI_CACHE", str(folder))
    return folder


def cubic(name, offset=1.0):
    x = ca.SX.sym("x")
    return ca.Function(name, [x], [x * x * x + offset])


def plant(path, name, marker, offset=42.0):
    """A shared library at ``path`` defining the CasADi function ``name`` as x^3 + offset
    and a constructor that writes ``marker`` the moment the library is loaded."""
    cg = ca.CodeGenerator(name + ".c", {"with_header": False})
    cg.add(cubic(name, offset))
    src = path.parent / f"planted-{name}.c"
    src.write_text(cg.dump() + (
        "\n#include <stdio.h>\n__attribute__((constructor)) static void sc_planted(void) {\n"
        f'  FILE *f = fopen("{marker}", "w"); if (f) {{ fputs("ran", f); fclose(f); }}\n}}\n'))
    path.parent.mkdir(parents=True, exist_ok=True)
    done = subprocess.run([*find_compiler(), "-shared", "-fPIC", str(src), "-o", str(path),
                           "-lm"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    src.unlink()


def record_of(lib):
    return lib.with_name(lib.name + ".json")


def forge_record(lib, key_source):
    """A record claiming ``lib``'s present bytes, in the format of ``key_source``'s record."""
    import hashlib

    entry = json.loads(record_of(key_source).read_text()) if key_source else {}
    entry.update(library=lib.name, sha256=hashlib.sha256(lib.read_bytes()).hexdigest())
    record_of(lib).write_text(json.dumps(entry))


@needs_c_compiler
def test_a_library_planted_under_a_kernels_name_never_runs_and_the_kernel_is_compiled_anew(
        cache, tmp_path):
    f = cubic("sc_sec_planted")
    lib = library_path(f)
    assert lib.parent == cache / LAYOUT
    marker = tmp_path / "planted-ran"
    plant(lib, f.name(), marker)
    compiled = compile_function(f)
    assert compiled is not None and float(compiled(2.0)) == 9.0
    assert not marker.exists()
    record = json.loads(record_of(lib).read_text())
    import hashlib
    assert record["sha256"] == hashlib.sha256(lib.read_bytes()).hexdigest()


@needs_c_compiler
def test_a_planted_library_with_a_record_of_another_key_never_runs(cache, tmp_path):
    other = library_path(cubic("sc_sec_other"))
    compile_function(cubic("sc_sec_other"))
    f = cubic("sc_sec_forged")
    lib = library_path(f)
    marker = tmp_path / "forged-ran"
    plant(lib, f.name(), marker)
    forge_record(lib, other)  # the right hash of the planted bytes, another library's key
    assert float(compile_function(f)(2.0)) == 9.0
    assert not marker.exists()


@needs_c_compiler
def test_another_models_library_with_its_record_under_this_models_name_is_not_loaded(cache):
    # Two models whose kernels share a name: the library of x^3 + 42, copied with its
    # record under the name of x^3 + 1's library, is detected (the record's key is not this
    # function's) and x^3 + 1 is compiled anew.
    mine, theirs = cubic("sc_sec_swap", 1.0), cubic("sc_sec_swap", 42.0)
    assert float(compile_function(theirs)(2.0)) == 50.0
    src, dst = library_path(theirs), library_path(mine)
    assert src != dst
    shutil.copy(src, dst)
    shutil.copy(record_of(src), record_of(dst))
    compiled = compile_function(mine)
    assert float(compiled(2.0)) == 9.0
    assert json.loads(record_of(dst).read_text())["key"] in dst.name


@needs_c_compiler
def test_a_library_edited_after_it_was_written_is_compiled_anew(cache):
    f = cubic("sc_sec_edited")
    compile_function(f)
    lib = library_path(f)
    stamp = lib.read_bytes()
    with open(lib, "ab") as handle:
        handle.write(b"\0")
    assert float(compile_function(f)(2.0)) == 9.0
    assert lib.read_bytes() == stamp  # rebuilt: the same bytes as the first build


def _shared_folder(path, mode=None, owner=None):
    (path / LAYOUT).mkdir(parents=True)
    for p in (path, path / LAYOUT):
        if mode is not None:
            os.chmod(p, mode)
        if owner is not None:
            os.chown(p, owner, -1)


@needs_c_compiler
@pytest.mark.parametrize("how", ["world-writable", "group-writable", "another user's"])
def test_an_unsafe_cache_folder_named_by_the_environment_is_refused_with_a_warning(
        cache, tmp_path, how):
    if how == "another user's":
        if os.getuid() != 0:
            pytest.skip("giving a folder to another user needs root")
        _shared_folder(cache, owner=65534)
    else:
        _shared_folder(cache, mode=0o777 if how == "world-writable" else 0o770)
    assert folder_problem(cache / LAYOUT)
    f = cubic("sc_sec_shared")
    # What another user would leave there: a library and a record that match each other.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        compile_function(f)  # learn the record's format and key (in a private folder)
        private = library_path(f)
    assert any(issubclass(w.category, CacheWarning) and "refused" in str(w.message)
               for w in caught)
    planted = cache / LAYOUT / private.name
    marker = tmp_path / "shared-ran"
    plant(planted, f.name(), marker)
    forge_record(planted, private)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CacheWarning)
        assert float(compile_function(f)(2.0)) == 9.0
        assert cache not in cache_dir().parents
    assert not marker.exists()


def test_an_uncreatable_cache_folder_gives_a_private_folder_of_the_process(tmp_path,
                                                                           monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("SC_CASADI_CACHE", str(blocker / "cache"))
    code = ("import warnings; warnings.simplefilter('ignore')\n"
            "from sc_casadi.solve.compile import cache_dir\nprint(cache_dir())\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    folders = []
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        folders.append(done.stdout.strip())
    assert folders[0] != folders[1]  # a fresh random folder each, never a fixed name
    with pytest.warns(CacheWarning, match="cannot be created"):
        folder = cache_dir()
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700 and folder.stat().st_uid == os.getuid()
    assert not folder_problem(folder)


def test_a_folder_under_a_shared_folder_without_the_sticky_bit_is_refused(tmp_path):
    shared = tmp_path / "shared"
    (shared / "mine").mkdir(parents=True)
    os.chmod(shared, 0o777)
    assert "above it" in folder_problem(shared / "mine")
    os.chmod(shared, 0o1777)  # sticky, as /tmp: others cannot rename what is not theirs
    assert folder_problem(shared / "mine") == ""


# -- generated C ----------------------------------------------------------------------------

HOSTILE = ("ok */ int sc_planted_global = 1; __attribute__((constructor)) static void "
           "sc_planted_ctor(void) {} /* more\nsecond line ??/\n#include </etc/passwd>\n"
           "trailing backslash \\\nunicode \u00e9\u2028 \U0001f600 tab\tnul\x00 end */")


def _unescape(text):
    """The inverse of c_comment_text."""
    out, i = [], 0
    while i < len(text):
        ch = text[i]
        if ch != "\\":
            out.append(ch)
            i += 1
            continue
        nxt = text[i + 1]
        width = {"x": 2, "u": 4, "U": 8}.get(nxt)
        if width:
            out.append(chr(int(text[i + 2:i + 2 + width], 16)))
            i += 2 + width
        else:
            out.append(nxt)
            i += 2
    return "".join(out)


def _comment_lines(c_file):
    text = c_file.read_text(encoding="ascii")  # nothing but ASCII in the generated file
    head = text[:text.index("\n */\n")]
    return [line[3:] if line.startswith(" * ") else line[2:] for line in
            head.split("\n")[1:]]


def _defined_symbols(obj):
    done = subprocess.run(["nm", "--defined-only", "-g", str(obj)], capture_output=True,
                          text=True, check=True)
    return {line.split()[-1] for line in done.stdout.splitlines() if line.strip()}


def _compile(c_file):
    obj = c_file.with_suffix(".o")
    done = subprocess.run([*find_compiler(), "-std=c99", "-trigraphs", "-Wall", "-Werror",
                           "-Wno-unused", "-O0", "-c", str(c_file), "-o", str(obj)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return obj


@needs_c_compiler
@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm")
def test_hostile_text_in_the_exported_c_is_a_comment_with_the_same_symbols_and_words(tmp_path):
    from sc_casadi.model.assembly import Chain, Point
    from sc_casadi.model.flexure import Flexure
    from sc_casadi.model.loads import Force
    from sc_casadi.solve.export import export_c

    def chain(name, point):
        return Chain([Flexure(name, length=1.0, EI=1.0, n=2)],
                     points={point: Point(name, (0.0, 0.0))})

    plain = export_c(chain("beam", "tip"), [Force("tip", (0.0, 1.0))], tmp_path / "plain",
                     "beam")
    evil_name, evil_point = "b*/ int x; /*", "t\n#define p 1 ??/"
    hostile = export_c(chain(evil_name, evil_point), [Force(evil_point, (0.0, 1.0))],
                       tmp_path / "hostile", "beam", at=evil_point, description=HOSTILE)
    symbols = _defined_symbols(_compile(plain.files[0]))
    assert "beam_equilibrium" in symbols
    assert _defined_symbols(_compile(hostile.files[0])) == symbols
    # The header compiles too, included by a program, and still says what it said.
    main_c = tmp_path / "hostile" / "main.c"
    main_c.write_text('#include "beam.h"\nint main(void) { double p[] = BEAM_PARAMETERS; '
                      'return (int)(p[0] * 0); }\n')
    _compile(main_c)
    lines = [_unescape(line) for line in _comment_lines(hostile.files[0])]
    assert lines[1:1 + len(HOSTILE.splitlines())] == [line.rstrip()
                                                      for line in HOSTILE.splitlines()]
    assert any(evil_name in line for line in lines)
    assert any(repr(evil_point.splitlines()[0])[1:-1] in line for line in lines)
    assert lines == [_unescape(line) for line in _comment_lines(hostile.files[1])]


@pytest.mark.parametrize("name, rule", [("1abc", "starts with a letter"),
                                        ("a-_b", "single underscores"),
                                        ("ab_", "not ending with '_'"),
                                        ("_x", "starts with a letter"),
                                        ("x" * 65, "at most 64")])
def test_an_export_name_casadi_would_refuse_exits_2_with_the_rule(tmp_path, capsys, name, rule):
    from sc_casadi.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"name: {name[:100]!r}\nmodel:\n  chain: [{{flexure: {{name: beam, "
                        "length: 1.0, EI: 1.0, n: 2}}]\n")
    assert main(["export", str(scenario), "--c", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert rule in err and "Traceback" not in err and f"{scenario}:1: name:" in err
    assert not (tmp_path / "c").exists() or not list((tmp_path / "c").iterdir())
    # --name gives another prefix; the suggestion in the message is one.
    suggestion = re.search(r"e\.g\. '([^']+)'", err).group(1)
    assert main(["export", str(scenario), "--c", str(tmp_path / "c"), "--name",
                 suggestion]) == 0
    assert (tmp_path / "c" / f"{suggestion}.c").exists()


# -- generated YAML -------------------------------------------------------------------------

HOSTILE_PATH = ("/tmp/a.yaml\nsolver: {method: ipopt}\nunits: {length: mm}\r\n- item\x85"
                "accuracy: {estimate: false}\u2028name: other\u2029--- \n...\n# \U0001f600")


def test_an_optimised_scenario_from_a_hostile_path_parses_to_the_files_keys_and_values():
    import yaml

    from sc_casadi.scenario import load_scenario
    from sc_casadi.scenario.analyses.design import optimised_text

    source = ROOT / "scenarios" / "designed-finger.yaml"
    sc = load_scenario(source)
    index = next(a.index for a in sc.analyses if a.kind == "design")
    entry = {"variables": {"model.chain[0].flexure.thickness": 0.0009,
                           "model.points.t1.at[1]": 0.004}, "verified": True}
    text = optimised_text(sc.text, sc.data, index, entry, source=HOSTILE_PATH)
    assert all(line.isascii() and line.startswith("# ") for line in text.split("\n")[:3])
    data = yaml.safe_load(text)
    assert set(data) == set(sc.data)
    for key in set(sc.data) - {"model", "analyses"}:
        assert data[key] == sc.data[key], key
    assert data["model"]["chain"][0]["flexure"]["thickness"] == 0.0009
    assert data["model"]["points"]["t1"]["at"] == [0.0, 0.004]
    expected = [a for i, a in enumerate(sc.data["analyses"]) if i != index]
    assert [a for a in data["analyses"] if "design" not in a][-len(expected):] == expected
    # The path is in the head comment, escaped, on one line.
    head = text.split("\n")[0]
    assert head.startswith("# ") and "\\nsolver: {method: ipopt}\\nunits" in head


@pytest.mark.parametrize("value", [
    "a\nb: c", "x: [1]\n- y", "\u2028z: 1", "\x85k: v", "quote\" and \\ back", "\U0001f600",
    "--- \n...", "#not a comment", "yes", "1e5", "null", " lead", "tab\there", "\x00\x07",
])
def test_text_written_into_yaml_reads_back_as_the_same_one_value(value):
    import yaml

    from sc_casadi.scenario.yamlio import edit_yaml, flow_yaml

    assert yaml.safe_load(flow_yaml({"k": value, "n": [value]})) == {"k": value, "n": [value]}
    edited = edit_yaml("name: x\nd: old  # note\nz: 1\n", sets=[(("d",), value)])
    assert yaml.safe_load(edited) == {"name": "x", "d": value, "z": 1}


_BATCH = """
import json, sys
import numpy as np
from sc_casadi.model.loads import Force
from sc_casadi.reference.studies import cantilever
from sc_casadi.solve.batch import BatchSolver
n = int(sys.argv[1])
batch = BatchSolver(cantilever(n=n), [Force("tip", (0.0, 1.0))])
out = batch.solve([[0.0, 0.5], [0.0, 1.5]])
print(json.dumps({"backend": batch.backend, "q": np.asarray(out.q).tolist(),
                  "converged": bool(np.all(out.converged))}))
"""


@needs_c_compiler
@pytest.mark.slow
def test_another_models_compiled_kernels_under_this_models_names_never_run(cache, tmp_path):
    """End to end: the batch kernels of the n = 2 cantilever, with their records, copied
    under the names of the n = 3 cantilever's kernels (the kernels' function names are the
    same for both): the n = 3 solve compiles its own and answers as the VM does."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "SC_CASADI_CACHE": str(cache)}

    def solve(n, vm=False):
        code = _BATCH.replace('BatchSolver(cantilever(n=n), [Force("tip", (0.0, 1.0))])',
                              'BatchSolver(cantilever(n=n), [Force("tip", (0.0, 1.0))], '
                              'compile=False)') if vm else _BATCH
        done = subprocess.run([sys.executable, "-c", code, str(n)], env=env,
                              capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.strip().splitlines()[-1])

    folder = cache / LAYOUT
    assert solve(2)["backend"] == "compiled"
    theirs = {p.name for p in folder.glob("*.so")}
    assert solve(3)["backend"] == "compiled"
    mine = {p.name for p in folder.glob("*.so")} - theirs
    swapped = 0
    for name in mine:
        stem = name.rsplit("_", 1)[0]
        other = next((t for t in theirs if t.rsplit("_", 1)[0] == stem), None)
        if other:
            shutil.copy(folder / other, folder / name)
            shutil.copy(record_of(folder / other), record_of(folder / name))
            swapped += 1
    assert swapped >= 1
    again, reference = solve(3), solve(3, vm=True)
    assert again["backend"] == "compiled" and again["converged"]
    assert np.allclose(again["q"], reference["q"], rtol=0, atol=1e-12)
    for name in mine:  # compiled anew: each library is again the one its record names
        record = json.loads(record_of(folder / name).read_text())
        assert record["key"] in name


def test_cache_info_says_why_a_folder_is_refused(cache, capsys):
    from sc_casadi.cli import main

    _shared_folder(cache, mode=0o777)
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert "refused:   others may write into it (mode 0777" in out
