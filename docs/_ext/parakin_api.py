"""Two directives for the API pages, so that no member list is written by hand.

``.. parakin-module:: parakin.cable.statics``
    The module's docstring, then every public member (its ``__all__``, or else the public
    names it defines), each documented once: classes with all their methods and
    properties, functions, constants (long values hidden). A name the module only
    re-exports from another documented module is listed as a link to its home instead.

``.. parakin-all::``
    A table of ``parakin.__all__``: each name (a link to its documentation), the first
    sentence of its docstring, its kind and its module.

Both register what they document. At the end of the build every name of
``parakin.__all__`` and every name a module page links to must have been documented,
every module in DOCUMENTED must have its page, and every public module must be either
in DOCUMENTED or in INTERNAL; else the build warns (an error under ``-W``). So a new
public function or module cannot be forgotten by the docs.

A third piece resolves the short public names that docstrings cite
(``:class:`parakin.CableRobot```, ``:func:`parakin.load_robot```, a bare
``:class:`ConvergenceError```) to where those objects are documented; and constants
without a ``#:`` comment no longer show the docstring of their type (``numpy.ndarray``).
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys

import numpy as np
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util import logging
from sphinx.util.docstrings import prepare_docstring
from sphinx.util.docutils import SphinxDirective

try:  # Sphinx >= 7.4
    from sphinx.util.parsing import nested_parse_to_nodes
except ImportError:  # pragma: no cover - older Sphinx
    nested_parse_to_nodes = None
    from sphinx.util.nodes import nested_parse_with_titles

logger = logging.getLogger(__name__)

#: Every module that an API page documents, in page order (an object's home is its
#: defining module when that is listed here, else the first listed module exporting it).
DOCUMENTED = [
    "parakin.cable.model", "parakin.cable.kinematics", "parakin.cable.statics",
    "parakin.cable.forces", "parakin.cable.tension", "parakin.cable.singularity",
    "parakin.cable.lsm", "parakin.cable.accuracy", "parakin.cable.fk", "parakin.cable.stiffness",
    "parakin.h4.model", "parakin.h4.kinematics", "parakin.h4.fk", "parakin.h4.fk_chapter",
    "parakin.h4.architecture", "parakin.h4.singularity", "parakin.h4.accuracy",
    "parakin.motion.trajectories", "parakin.motion.fast2001", "parakin.motion.profiles",
    "parakin.motion.control", "parakin.motion.tracking",
    "parakin.geometry", "parakin.solvers",
    "parakin.scans.grid", "parakin.scans.metrics", "parakin.scans.run",
    "parakin.scans.result", "parakin.scans.search",
    "parakin.io.load", "parakin.io.examples", "parakin.io.toml", "parakin.io.caspr",
    "parakin.io.wirex",
    "parakin.papers", "parakin.papers.su2001", "parakin.papers.h4_chapter",
    "parakin.report.analyze", "parakin.report.cli",
    "parakin.errors", "parakin.status", "parakin.config", "parakin.certify",
]

#: Public modules deliberately without an API page: packages whose ``__init__`` only
#: re-exports (their docstrings open the pages of their submodules) and the report's
#: internals (section builders, plots, rendering), which are not an API.
INTERNAL = [
    "parakin.cable", "parakin.h4", "parakin.motion", "parakin.scans", "parakin.io",
    "parakin.report", "parakin.report.presets", "parakin.report.render",
    "parakin.report.sections", "parakin.report.sections.accuracy",
    "parakin.report.sections.architecture", "parakin.report.sections.fk",
    "parakin.report.sections.forces", "parakin.report.sections.robot",
    "parakin.report.sections.scan", "parakin.report.sections.singularity",
    "parakin.report.sections.statics", "parakin.report.sections.wrench", "parakin.report.sections.sag_stiffness",
    "parakin.report.sections.sag_wrench",
    "parakin.report.sections.sag_tracking", "parakin.report.plots",
    "parakin.report.plots.accuracy", "parakin.report.plots.h4", "parakin.report.plots.scan",
    "parakin.report.plots.singularity", "parakin.report.plots.wrench",
]

#: Longest constant value shown inline; longer ones are documented without their value.
MAX_VALUE_REPR = 100


def _is_routine_or_class(obj) -> bool:
    return inspect.isclass(obj) or inspect.isroutine(obj)


def public_names(mod) -> list[str]:
    """The module's ``__all__``, else the public names it defines, in source order."""
    names = getattr(mod, "__all__", None)
    if names is not None:
        return [n for n in names if not n.startswith("_") or n == "__version__"]
    own = []
    for n, v in vars(mod).items():
        if n.startswith("_") or inspect.ismodule(v):
            continue
        if _is_routine_or_class(v) and getattr(v, "__module__", None) == mod.__name__:
            own.append(n)
    return own


def _assigns(modname: str, name: str) -> bool:
    try:
        src = inspect.getsource(sys.modules[modname])
    except (OSError, TypeError):
        return False
    return re.search(rf"^{re.escape(name)}\s*(:[^=\n]*)?=", src, flags=re.M) is not None


def home_of(name: str, obj) -> str | None:
    """Dotted path where ``obj`` (known as ``name``) is documented, or None."""
    if inspect.ismodule(obj):
        return obj.__name__
    defining = getattr(obj, "__module__", None) if _is_routine_or_class(obj) else None
    if defining in DOCUMENTED:
        qual = getattr(obj, "__qualname__", name)
        return f"{defining}.{qual}"
    exporters = [m for m in DOCUMENTED
                 if name in public_names(importlib.import_module(m))
                 and getattr(sys.modules[m], name, None) is obj]
    # a constant knows no module: prefer the one whose source assigns it
    for modname in exporters:
        if _assigns(modname, name):
            return f"{modname}.{name}"
    if exporters:
        return f"{exporters[0]}.{name}"
    if defining is not None and not defining.startswith("parakin"):
        # defined outside the package and re-exported: the documented parakin name
        for modname in DOCUMENTED:
            if name in public_names(importlib.import_module(modname)):
                return f"{modname}.{name}"
    return None


def _kind(obj) -> str:
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isroutine(obj):
        return "function"
    return "data"


#: A full stop that ends a sentence: not the one of "Eq.", "et al.", "s.t.", "e.g." ...
_SENTENCE_END = re.compile(r"(?<!\bEq)(?<!\bEqs)(?<!\bal)(?<!\bs\.t)(?<!\be\.g)(?<!\bi\.e)"
                           r"(?<!\bFig)(?<!\bcf)(?<!\bvs)(?<!\bNo)\.\s+(?=[A-Z(`\"])")


def _join(*parts) -> str:
    return " ".join(p for p in parts if p)


def _summary(obj) -> str:
    if _kind(obj) == "data":
        return ""
    doc = inspect.getdoc(obj) or ""
    para = doc.strip().split("\n\n")[0].replace("\n", " ").strip()
    # first sentence, at most ~160 characters
    m = _SENTENCE_END.search(para)
    cut = m.start() if m else -1
    if 0 < cut < 160:
        para = para[: cut + 1]
    elif len(para) > 160:
        para = para[:157].rsplit(" ", 1)[0] + " …"
    # never leave an inline literal or role open where the sentence was cut
    while para.count("`") % 2:
        para = para[: para.rfind("`")].rsplit(" ", 1)[0] + " …"
    return para


#: Types whose instances carry no docstring of their own: a constant of these types can be
#: documented only by a ``#:`` comment (or a string after it) in the source.
_PLAIN = (np.ndarray, np.generic, dict, list, tuple, set, frozenset, str, bytes, int, float, complex)


def _drop_type_docstring(app, what, name, obj, options, lines):
    """A constant without its own ``#:`` comment would show the docstring of its *type*
    (``numpy.ndarray``, ``dict``, ...): numpy's own markup, which warns here and says
    nothing about the constant. Drop exactly that text; a ``#:`` comment is kept."""
    if what not in ("data", "attribute") or not isinstance(obj, _PLAIN):
        return
    own = [ln.rstrip() for ln in prepare_docstring(getattr(obj, "__doc__", None) or "")]
    got = [ln.rstrip() for ln in lines]
    while own and not own[-1]:
        own.pop()
    while got and not got[-1]:
        got.pop()
    if got and got == own:
        lines[:] = []


def _state(env):
    if not hasattr(env, "parakin_documented"):
        env.parakin_documented = {}   # dotted name -> docname
        env.parakin_wanted = {}       # dotted name -> (docname, lineno, why)
        env.parakin_modules = {}      # module name -> docname
    return env


def _parse(directive, lines):
    """Generated reST lines → nodes (titles allowed: module docstrings have sections)."""
    src, _ = directive.get_source_info()
    content = StringList(lines, source=src)
    if nested_parse_to_nodes is not None:
        return nested_parse_to_nodes(directive.state, content, allow_section_headings=True)
    node = nodes.container()
    nested_parse_with_titles(directive.state, content, node)
    return node.children


class ParakinModule(SphinxDirective):
    required_arguments = 1

    def run(self):
        modname = self.arguments[0]
        env = _state(self.env)
        mod = importlib.import_module(modname)
        env.parakin_modules[modname] = env.docname
        if modname not in DOCUMENTED:
            logger.warning("parakin-module %s is not in DOCUMENTED (docs/_ext/parakin_api.py)",
                           modname, location=self.get_location())
        lines = [f".. automodule:: {modname}", ""]
        seen = []
        for name in public_names(mod):
            obj = getattr(mod, name, None)
            full = f"{modname}.{name}"
            if obj is None and not hasattr(mod, name):
                logger.warning("%s lists %r in __all__ but has no such attribute", modname, name,
                               location=self.get_location())
                continue
            if inspect.ismodule(obj):
                seen.append(f"* ``{name}``: :py:mod:`{obj.__name__}`")
                continue
            home = home_of(name, obj)
            if home is not None and home != full and home.rsplit(".", 1)[0] != modname:
                seen.append(f"* ``{name}``: :py:obj:`{home}`")
                env.parakin_wanted[home] = (env.docname, self.lineno, full)
                continue
            kind = _kind(obj)
            if kind in ("class", "exception"):
                lines += [f".. autoclass:: {full}", "   :members:", "   :undoc-members:"]
                if obj.__bases__ != (object,):
                    lines += ["   :show-inheritance:"]  # "Bases: object" says nothing
                lines += [""]
            elif kind == "function":
                lines += [f".. autofunction:: {full}", ""]
            else:
                lines += [f".. autodata:: {full}"]
                if len(repr(obj)) > MAX_VALUE_REPR:
                    lines += ["   :no-value:"]
                lines += [""]
            env.parakin_documented[full] = env.docname
        if seen:
            lines += [".. rubric:: Also available here", ""] + seen + [""]
        return self._parse(lines)

    def _parse(self, lines):
        return _parse(self, lines)


class ParakinAll(SphinxDirective):
    """The table of ``parakin.__all__``."""

    def run(self):
        import parakin

        env = _state(self.env)
        rows = []
        for name in parakin.__all__:
            obj = getattr(parakin, name)
            kind = _kind(obj)
            if name == "__version__":
                rows.append((f"``pk.{name}``", f"The package version, ``{obj!r}``."))
                continue
            home = home_of(name, obj)
            if home is None:
                logger.warning("pk.%s is documented on no API page (add its module to an API page "
                               "and to DOCUMENTED in docs/_ext/parakin_api.py)", name,
                               location=self.get_location())
                rows.append((f"``pk.{name}``", _summary(obj)))
                continue
            if kind == "module":
                rows.append((f":py:mod:`pk.{name} <{home}>`",
                             _join(_summary(obj), f"(module :py:mod:`{home}`)")))
                continue
            env.parakin_wanted[home] = (env.docname, self.lineno, f"pk.{name}")
            modname = home.rsplit(".", 1)[0]
            if modname not in sys.modules:  # a nested name: name its module instead
                modname = getattr(obj, "__module__", modname)
            rows.append((f":py:obj:`pk.{name} <{home}>`",
                         _join(_summary(obj), f"({kind} in :py:mod:`{modname}`)")))
        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", "",
                 "   * - name", "     - summary"]
        for r in rows:
            lines.append(f"   * - {r[0]}")
            lines.append(f"     - {r[1]}")
        return _parse(self, lines)


def _check(app, env):
    """Every name the table links to was documented by a parakin-module directive, every
    module of DOCUMENTED has its directive, and every public parakin module is either
    documented or named in INTERNAL."""
    import pkgutil

    import parakin

    _state(env)
    for full, (docname, lineno, why) in sorted(env.parakin_wanted.items()):
        if full not in env.parakin_documented:
            logger.warning("%s (%s) is linked from the API index but documented nowhere", full, why,
                           location=(docname, lineno))
    for modname in DOCUMENTED:
        if modname not in env.parakin_modules:
            logger.warning("%s is in DOCUMENTED but no page has `.. parakin-module:: %s`",
                           modname, modname)
    for info in pkgutil.walk_packages(parakin.__path__, "parakin."):
        name = info.name
        if any(part.startswith("_") for part in name.split(".")[1:]):
            continue
        if name not in DOCUMENTED and name not in INTERNAL:
            logger.warning("public module %s is neither documented (DOCUMENTED) nor listed "
                           "as INTERNAL in docs/_ext/parakin_api.py", name)


def _redirect(target: str, modname: str | None) -> str | None:
    """The documented name of a re-exported object: ``parakin.CableRobot`` →
    ``parakin.cable.model.CableRobot``, ``parakin.H4.fk`` → ``parakin.h4.model.H4.fk``;
    a bare name that the docstring's module (or its package, ``parakin`` or
    ``parakin.errors``) has, such as ``ConvergenceError`` or ``Status``, too. None if not
    ours."""
    import parakin

    parts = target.split(".")
    if parts[0] != "parakin":
        scopes = []
        if modname:
            bits = modname.split(".")
            scopes = [".".join(bits[:i]) for i in range(len(bits), 0, -1)]
        for scope in scopes + ["parakin", "parakin.errors"]:
            here = sys.modules.get(scope)
            if here is not None and hasattr(here, parts[0]):
                parts = scope.split(".") + parts
                break
        else:
            return None
    # the longest importable module prefix, then one attribute of it
    for cut in range(len(parts) - 1, 0, -1):
        mod = sys.modules.get(".".join(parts[:cut]))
        if mod is None or not hasattr(mod, parts[cut]):
            continue
        obj = getattr(mod, parts[cut])
        home = home_of(parts[cut], obj)
        if home is None:
            return None
        return ".".join([home] + parts[cut + 1:])
    return None


def _missing_reference(app, env, node, contnode):
    """Docstrings cite the public names (``:class:`parakin.CableRobot```); resolve them to
    where the object is documented. Anything else stays unresolved (plain text)."""
    if node.get("refdomain") != "py" or node.get("parakin_redirected"):
        return None
    new = _redirect(node["reftarget"], node.get("py:module"))
    if new is None or new == node["reftarget"]:
        return None
    node["parakin_redirected"] = True
    node["reftarget"] = new
    py = env.get_domain("py")
    return py.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], new, node, contnode)


def _purge(app, env, docname):
    _state(env)
    env.parakin_documented = {k: v for k, v in env.parakin_documented.items() if v != docname}
    env.parakin_wanted = {k: v for k, v in env.parakin_wanted.items() if v[0] != docname}
    env.parakin_modules = {k: v for k, v in env.parakin_modules.items() if v != docname}


def _merge(app, env, docnames, other):
    _state(env)
    _state(other)
    env.parakin_documented.update(other.parakin_documented)
    env.parakin_wanted.update(other.parakin_wanted)
    env.parakin_modules.update(other.parakin_modules)


def setup(app):
    app.add_directive("parakin-module", ParakinModule)
    app.add_directive("parakin-all", ParakinAll)
    app.connect("autodoc-process-docstring", _drop_type_docstring, priority=100)  # before napoleon
    app.connect("env-check-consistency", _check)
    app.connect("missing-reference", _missing_reference)
    app.connect("env-purge-doc", _purge)
    app.connect("env-merge-info", _merge)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True,
            "env_version": 1}
