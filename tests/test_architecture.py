"""The layout is the architecture: layers import downward only, no cycles, no private names
across modules, no function-level imports to dodge a cycle (CONTRIBUTING.md draws the layers)."""

import ast
import functools
import importlib
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sc_casadi"

# Bottom to top: a module may import from its own layer or the layers below it.
LAYERS = (
    ("errors", "version", "cache", "fileio", "lazy"),
    ("model",),
    ("solve",),
    ("analysis",),
    ("reference",),
    ("plotting",),
    ("scenario",),
    ("validation",),  # the paper's figures: run by ``sc-casadi paper`` only
    ("cli",),
)
# The public facade re-exports every layer; ``python -m sc_casadi`` runs the CLI.
FACADES = ("sc_casadi", "sc_casadi.__main__")
# The CLI imports each command's machinery when that command runs (start-up time).
LAZY_IMPORTS_ALLOWED = ("cli",)


def layer_of(module):
    """The layer index of a dotted module name inside the package."""
    top = module.split(".")[1]
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"{module}: its folder {top!r} is in no layer; add it to LAYERS")


def modules():
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def resolve(module, node):
    """The absolute names imported by an ``Import``/``ImportFrom`` node, with the names."""
    if isinstance(node, ast.Import):
        return [(a.name, None) for a in node.names if a.name.startswith("sc_casadi")]
    if node.level == 0:
        if not (node.module or "").startswith("sc_casadi"):
            return []
        base = node.module
    else:
        package = module.split(".")
        is_package = MODULES[module].name == "__init__.py"
        keep = len(package) - node.level + (1 if is_package else 0)
        base = ".".join(package[:keep] + ([node.module] if node.module else []))
    out = []
    for alias in node.names:
        candidate = f"{base}.{alias.name}"
        out.append((candidate if candidate in MODULES else base, alias.name))
    return out


MODULES = modules()


@functools.cache
def tree_of(module):
    """The parsed source of one module (parsed once: every check of this file reads it)."""
    return ast.parse(MODULES[module].read_text())


def type_checking_block(tree):
    """The module-level ``if TYPE_CHECKING:`` block's statements (a lazy facade's imports)."""
    for node in tree.body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) \
                and node.test.id == "TYPE_CHECKING":
            return node.body
    return []


@functools.cache
def imports_of(module):
    """``(target module, imported name, lineno, at top level)`` of one module; the imports
    of a module-level ``if TYPE_CHECKING:`` block count as top level (a lazy facade's)."""
    tree = tree_of(module)
    top = {id(n) for n in tree.body} | {id(n) for n in type_checking_block(tree)}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            for target, name in resolve(module, node):
                found.append((target, name, node.lineno, id(node) in top))
    return tuple(found)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m not in FACADES))
def test_layers_import_downward_only(module):
    mine = layer_of(module)
    for target, _, line, _ in imports_of(module):
        if target == "sc_casadi":
            raise AssertionError(f"{module}:{line} imports the facade sc_casadi; import the "
                                 "defining module instead")
        assert layer_of(target) <= mine, (
            f"{module}:{line} imports {target}, a higher layer ({LAYERS[layer_of(target)]} "
            f"above {LAYERS[mine]})")


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_private_name_is_used_outside_its_module(module):
    tree = tree_of(module)
    imported_modules = set()
    for target, name, line, _ in imports_of(module):
        if name is not None and name.startswith("_") and not name.startswith("__"):
            raise AssertionError(f"{module}:{line} imports the private {name} from {target}")
        if name is None or target.endswith("." + name):
            imported_modules.add(name or target.split(".")[-1])
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in imported_modules and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            raise AssertionError(f"{module}:{node.lineno} uses {node.value.id}.{node.attr}, "
                                 "a private name of another module")


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m not in FACADES))
def test_no_function_level_import_outside_the_cli(module):
    if module.split(".")[1] in LAZY_IMPORTS_ALLOWED:
        return
    for target, _, line, top in imports_of(module):
        assert top, (f"{module}:{line} imports {target} inside a function; import at the top "
                     "(a cycle it would dodge is a layering error)")


def test_the_module_import_graph_has_no_cycle():
    graph = {m: {t for t, _, _, _ in imports_of(m) if t in MODULES and t != m}
             for m in MODULES if m not in FACADES}
    # A package's __init__ importing its own modules is not an edge back into the package.
    done, stack = set(), []

    def visit(m):
        if m in stack:
            cycle = stack[stack.index(m):] + [m]
            raise AssertionError("import cycle: " + " -> ".join(cycle))
        if m in done or m not in graph:
            return
        stack.append(m)
        for t in sorted(graph[m]):
            visit(t)
        stack.pop()
        done.add(m)

    for m in sorted(graph):
        visit(m)


def test_the_checker_sees_an_upward_import():
    """The layer test is not vacuous: a model module importing the scenario layer fails."""
    assert layer_of("sc_casadi.scenario.run") > layer_of("sc_casadi.model.flexure")
    assert any(t.startswith("sc_casadi.model") for t, _, _, _ in
               imports_of("sc_casadi.solve.nested"))


def test_no_module_keeps_its_own_cache_of_built_objects():
    """Built functions live in sc_casadi.cache (bounded, cleared by clear_caches): a module
    dict or functools cache of them would grow without bound and survive clear_caches."""
    allowed = {"sc_casadi.scenario.analyses.base": {"REGISTRY"}}  # the kinds, not a cache
    for module in MODULES:
        tree = tree_of(module)
        for node in tree.body:
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict):
                for target in node.targets:
                    name = getattr(target, "id", "")
                    if not node.value.keys and name not in allowed.get(module, set()):
                        raise AssertionError(f"{module}:{node.lineno}: an empty module-level "
                                             f"dict {name} (a cache?); use sc_casadi.cache")
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef):
                for deco in node.decorator_list:
                    text = ast.unparse(deco)
                    # (functools.cached_property is an attribute of one object, made once:
                    # it lives and dies with the object, which sc_casadi.cache holds;
                    # sc_casadi.cache.cached_part is that, weighed into the object's entry.)
                    assert text in ("cached_property", "functools.cached_property",
                                    "cached_part") or \
                        not text.startswith(("cache", "lru_cache", "functools.cache",
                                             "functools.lru_cache")), (
                        f"{module}:{node.lineno}: @{text}; use sc_casadi.cache.memoized")


# Packages whose public names are loaded on first use (PEP 562), for start-up time.
LAZY_FACADES = ("sc_casadi", "sc_casadi.scenario")


@pytest.mark.parametrize("package", LAZY_FACADES)
def test_a_lazy_facade_loads_exactly_the_names_its_type_checking_imports_declare(package):
    """The ``_LAZY`` table (name -> module) and the ``if TYPE_CHECKING:`` imports say the same,
    and every name of ``__all__`` resolves to the object its defining module has."""
    tree = tree_of(package)
    declared = {}
    for node in type_checking_block(tree):
        assert isinstance(node, ast.ImportFrom) and node.level == 1, ast.dump(node)
        declared.update({a.name: node.module for a in node.names})
    facade = importlib.import_module(package)
    assert facade._LAZY == declared
    assert set(facade.__all__) - {"__version__"} == set(declared)
    for name in facade.__all__:
        if name in declared:
            defining = importlib.import_module(f"{package}.{declared[name]}")
            assert getattr(facade, name) is getattr(defining, name), name
    with pytest.raises(AttributeError):
        facade.no_such_name  # noqa: B018
