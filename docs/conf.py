"""Sphinx configuration of the epd documentation site (``make docs``).

Pages are MyST Markdown; the API reference comes from the docstrings (autodoc + numpydoc). The build runs with
warnings as errors and nitpicky references; no page fetches anything from the network.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

import epd  # noqa: E402

# MDAnalysis logs, at import, that the optional netCDF4 (AMBER files) is missing: nothing the site uses
logging.getLogger("MDAnalysis.coordinates.AMBER").setLevel(logging.ERROR)

project = "epd"
author = "the epd developers"
copyright = "the epd developers"
version = release = epd.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
        "sphinx.ext.mathjax",
    "numpydoc",
]

source_suffix = {".md": "markdown"}
root_doc = "index"
# Not pages of the site: the report's data, the figures' tables, build output
exclude_patterns = ["_build", "reproduction/data", "reproduction/figures", "figures", "**/_includes"]

myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 4
# the repository's own files (tests/, benchmarks/, workflow/, ...) are linked as code, not fetched
myst_url_schemes = ["http", "https", "mailto"]

html_theme = "furo"
html_title = f"epd {release}"
# MathJax is loaded from a CDN by the reader's browser, never during the build
mathjax_path = "https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js"

# each object is documented where it is defined: a package that re-exports a name (its __all__) does not repeat it
autodoc_default_options = {"members": True, "undoc-members": False, "ignore-module-all": True}
autodoc_member_order = "bysource"
# signatures keep their annotations as written (``np.ndarray``, ``Path``): without intersphinx (no network
# here) numpy's and the standard library's classes cannot be linked, so they are shown, not resolved
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
autodoc_mock_imports: list[str] = []

# numpydoc loads autosummary; the reference is written with automodule, nothing to generate
autosummary_generate = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

nitpicky = True
# Outside names no build here can resolve (intersphinx would need the network): numpy, the standard library,
# MDAnalysis, LAMMPS. Every epd name must resolve.
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|npt|numpy\.typing|numpy\.ndarray|ndarray|ArrayLike|NDArray)(\..*)?"),
    (r"py:.*", r"(MDAnalysis|mda|lammps|matplotlib|scipy|argparse|pathlib|collections|typing|dataclasses|enum|os|io|json|subprocess"
               r"|concurrent|threading|signal|types|abc|re|datetime|contextlib|functools|hashlib)(\..*)?"),
    (r"py:class", r"(Path|Iterable|Iterator|Sequence|Mapping|MutableMapping|Callable|Any|Literal|Self|TextIO|IO"
                  r"|Generator|float|int|str|bool|dict|list|tuple|set|frozenset|bytes|object|None|type|optional"
                  r"|callable|array|array_like|array-like|scalar|sequence|mapping|iterable|path|file|default)"),
    # builtin generics of dataclass fields, which numpydoc splits at the comma (dict[str, tuple[...]])
    (r"py:class", r"(dict|list|tuple|set|frozenset|type)\[.*"),
    (r"py:class", r".*\]+"),
]

linkcheck_ignore = [r"https?://.*"]  # only internal links are checked: no network here
linkcheck_anchors = False


# -- tolerant toctrees ------------------------------------------------------------------------------------------
# index.md lists pages; an entry written "?NAME" or "?GLOB" is optional: it becomes the pages that exist and
# that no other entry of index.md names (pages other branches add join the site when merged, and a missing one
# is no warning). Sphinx itself warns about a listed page that is missing and about a glob that matches nothing.
DOCS = Path(__file__).resolve().parent


def _page_names() -> list[str]:
    skip = [DOCS / p for p in ("_build", "reproduction", "figures")]
    return sorted(str(p.relative_to(DOCS).with_suffix("")) for p in DOCS.rglob("*.md")
                  if not any(p.is_relative_to(s) for s in skip) and "_includes" not in p.parts)


def expand_optional_entries(text: str, pages: list[str]) -> str:
    """index.md with each ``?pattern`` toctree entry replaced by the existing pages it matches (see above)."""
    import fnmatch

    lines = text.splitlines()
    named = {ln.strip() for ln in lines if ln.strip() and not ln.strip().startswith(("?", "`", ":", "#"))}
    taken = set(named) | {"index"}
    out = []
    for ln in lines:
        s = ln.strip()
        if not s.startswith("?"):
            out.append(ln)
            continue
        pattern = s[1:]
        for page in pages:
            if page not in taken and fnmatch.fnmatchcase(page, pattern) and ("/" in pattern or "/" not in page):
                out.append(page)
                taken.add(page)
    return "\n".join(out) + "\n"


def _on_source_read(app, docname, source):
    if docname == "index":
        source[0] = expand_optional_entries(source[0], _page_names())


# -- the API reference -----------------------------------------------------------------------------------------
def _skip_foreign_member(app, what, name, obj, skip, options):
    """Document epd's own objects only: a name bound to scipy's or MDAnalysis' object (an import, or a class
    attribute such as ``check_slice_indices = ProtoReader.check_slice_indices``) is theirs to document."""
    import inspect

    module = getattr(obj, "__module__", None)  # a type alias of epd (typing's objects) is epd's to document
    if isinstance(module, str) and (inspect.isroutine(obj) or inspect.isclass(obj)) and not module.startswith("epd"):
        return True
    return None


def _resolve_short_epd_name(app, env, node, contnode):
    """A docstring names an epd object by its short name (``:class:`DumpTrajectory```) or by the package that
    re-exports it (``epd.analysis.DumpTrajectory``): resolve it to the one epd object of that name, wherever it is
    documented. No match or several: the reference stays unresolved (a warning, so an error in ``make docs``)."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    if target.startswith("epd.") or "." not in target:
        last = target.rsplit(".", 1)[-1]
        domain = env.get_domain("py")
        hits = sorted({name for name, *_ in domain.get_objects()
                       if name.startswith("epd.") and name.rsplit(".", 1)[-1] == last})
        if len(hits) == 1:
            from sphinx.util.nodes import make_refnode

            obj = domain.objects[hits[0]]
            return make_refnode(app.builder, node["refdoc"], obj.docname, obj.node_id, contnode, hits[0])
    return None


def _reread_index(app, env, added, changed, removed):
    """index.md's optional entries depend on which pages exist: read it again whenever pages come or go."""
    return ["index"] if added or removed else []


def setup(app):
    app.connect("source-read", _on_source_read)
    app.connect("env-get-outdated", _reread_index)
    app.connect("autodoc-skip-member", _skip_foreign_member)
    app.connect("missing-reference", _resolve_short_epd_name)
