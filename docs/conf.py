"""Sphinx configuration of the parakin documentation.

Build (warnings are errors): ``python3 -m sphinx -W --keep-going -b html docs docs/_build/html``
or ``make docs`` / ``bash docs/build.sh``. parakin itself must be importable (an installed
or editable package, or ``PYTHONPATH=python`` with a built ``parakin/_core`` extension):
autodoc imports it to read the docstrings.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import parakin  # noqa: E402  (fails loudly when the package is not importable)

project = "parakin"
author = "the parakin developers"
copyright = "the parakin developers, MIT licence"
release = parakin.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "myst_parser",
    "parakin_api",  # docs/_ext/parakin_api.py: the table of parakin.__all__, checked
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path = []

# --- autodoc / napoleon (numpy style) ------------------------------------------------
# Member lists come from docs/_ext/parakin_api.py (``parakin-module``), which passes
# ``:members:`` / ``:undoc-members:`` per class (dataclass fields and undocumented methods
# are listed too); a plain ``automodule`` (package overviews) shows the docstring only.
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "signature"
autodoc_preserve_defaults = True  # show ``np.inf``, ``G0`` as written, not their repr
autoclass_content = "class"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
# Parameters as one field list with the types as plain text: a ``:type:`` field would make
# every word of a numpy type ("(m, 3) array_like") a cross-reference, and "m" or "k"
# would then link to some unrelated attribute of that name.
napoleon_use_param = False
napoleon_use_ivar = True

# --- MyST (the Markdown pages: README, conventions, derivation notes, benchmarks) ------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# --- HTML ------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"parakin {release}"
html_static_path = []
html_show_sourcelink = False
