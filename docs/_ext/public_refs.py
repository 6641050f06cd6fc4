"""Cross-references in docstrings, resolved to the public names and checked for existence.

The API reference documents each public name where users import it (``sc_casadi.Flexure``,
``sc_casadi.scenario.load_scenario``), while docstrings refer to names as their own module
sees them (``:func:`buckling_path``` inside ``sc_casadi.analysis.buckling``,
``:class:`~sc_casadi.model.loads.Gravity```). The build runs nitpicky (``-n`` in conf.py)
so that a reference to nothing is an error; this handler, for a Python reference Sphinx
could not find:

* links it to the documented public name when the object it names *is* a public object
  (the same function or class, found from the docstring's module and class);
* leaves it as plain text when it names an existing object that is not documented (an
  internal helper, or CasADi's own ``casadi.rootfinder``): not broken, just not a page;
* otherwise lets Sphinx warn: the name does not exist (a typo, or a renamed function),
  which ``-W`` makes an error.
"""

import importlib
import re

PACKAGES = ("sc_casadi", "sc_casadi.scenario", "sc_casadi.cli")
#: Filled when the builder starts: the public objects and their documented names.
PUBLIC = {}


def _public():
    """``{id(object): its documented dotted name}`` for every public name."""
    out = {}
    for pkg in PACKAGES:
        mod = importlib.import_module(pkg)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if callable(obj) or isinstance(obj, type):
                out.setdefault(id(obj), f"{pkg}.{name}")
    return out


def lookup(path):
    """The object a dotted ``path`` names (a module, then attributes), or raise LookupError."""
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for part in parts[i:]:
                obj = getattr(obj, part)
        except AttributeError:
            break
        return obj
    raise LookupError(path)


def candidates(target, module, cls, source):
    """The absolute paths a reference may mean: inside the object whose docstring holds it
    and its enclosing class, module and packages (as that module's code sees names), inside
    the page's module and class, then as written and from the public packages."""
    target = target.lstrip(".~")
    out = []
    m = re.search(r"docstring of ([\w.]+)", source or "")
    if m:
        parts = m[1].split(".")
        out += [".".join(parts[:i] + [target]) for i in range(len(parts), 0, -1)]
    if module and cls:
        out.append(f"{module}.{cls}.{target}")
    if module:
        out.append(f"{module}.{target}")
    out.append(target)
    out += [f"{pkg}.{target}" for pkg in PACKAGES]
    return out


def missing_reference(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    public = PUBLIC
    target = node["reftarget"]
    paths = candidates(target, node.get("py:module"), node.get("py:class"), node.source)
    for path in paths:
        try:
            obj = lookup(path)
        except LookupError:
            continue
        documented = public.get(id(obj))
        if documented is None and "." in path:
            # a method or property of a public class: the class's documented name
            owner_path, attr = path.rsplit(".", 1)
            try:
                owner = public.get(id(lookup(owner_path)))
            except LookupError:
                owner = None
            documented = f"{owner}.{attr}" if owner else None
        if documented:
            domain = env.get_domain("py")
            for typ in ("obj", node["reftype"]):
                ref = domain.resolve_xref(env, node.get("refdoc", ""), app.builder, typ,
                                          documented, node, contnode)
                if ref is not None:
                    return ref
        return contnode  # an existing object without a page of its own
    if node["reftype"] == "attr":
        # an instance attribute (set in __init__, not on the class): its class must exist
        for path in paths:
            try:
                if isinstance(lookup(path.rsplit(".", 1)[0]), type):
                    return contnode
            except LookupError:
                continue
    return None  # names nothing: Sphinx warns (an error with -W)


def builder_inited(app):
    PUBLIC.update(_public())


def setup(app):
    app.connect("builder-inited", builder_inited)
    app.connect("missing-reference", missing_reference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
