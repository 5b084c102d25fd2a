#!/usr/bin/env bash
# Strict documentation build: HTML in docs/_build/html, every Sphinx warning is an error.
# Installs nothing. Needs the `docs` extra (python3 -m pip install -e ".[docs]") and an
# importable parakin (an installed package, or PYTHONPATH=python with a built extension):
# autodoc imports it to read the docstrings.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PY:-python3}"
"$PY" -c 'import sphinx, myst_parser, furo' 2>/dev/null || {
    echo "docs/build.sh: sphinx, myst-parser or furo missing: python3 -m pip install -e \".[docs]\"" >&2
    exit 2
}
"$PY" -c 'import parakin' || { echo "docs/build.sh: parakin is not importable" >&2; exit 2; }
start=$(date +%s)
# -E: read every page afresh, so a cached page cannot hide its warnings
"$PY" -m sphinx -W --keep-going -E -b html docs docs/_build/html "$@"
echo "docs built in $(( $(date +%s) - start )) s: docs/_build/html/index.html"
