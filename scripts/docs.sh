#!/usr/bin/env bash
# The documentation site: `mkdocs build --strict` (any warning fails it) into site/, or into
# the directory given as $1. The API reference reads the built extension's docstrings, so the
# package must be built into .venv first (scripts/setup.sh); the site's tools are the `docs`
# extra of pyproject.toml, installed here when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
py="${PYTHON:-.venv/bin/python}"
out="${1:-site}"
if ! "$py" -c "import it2fpid._core" 2>/dev/null; then
    echo "scripts/docs.sh: it2fpid._core does not import with $py: build it first (bash scripts/setup.sh)" >&2
    exit 1
fi
if ! "$py" -c "import mkdocs, mkdocstrings_handlers.python, material" 2>/dev/null; then
    # the docs extra's requirements, without building the package again
    mapfile -t reqs < <("$py" - <<'PY'
import ast, re
text = open("pyproject.toml", encoding="utf-8").read()
# one line, a list literal (its entries may hold brackets: "mkdocstrings[python]")
for req in ast.literal_eval(re.search(r"^docs = (\[.*\])\s*$", text, re.M).group(1)):
    print(req)
PY
)
    "$py" -m pip install -q "${reqs[@]}"
fi
# the signatures come from python/ (the stubs), the docstrings from the package that imports
built=$("$py" -c "import pathlib, it2fpid; print(pathlib.Path(it2fpid.__file__).resolve().parent)")
if [ "$built" != "$(cd python/it2fpid && pwd -P)" ]; then
    echo "scripts/docs.sh: note: the docstrings are those of the it2fpid built in $built" >&2
fi
start=$(date +%s)
NO_MKDOCS_2_WARNING=1 "$py" -m mkdocs build --strict --site-dir "$out"
echo "scripts/docs.sh: $(find "$out" -name index.html | wc -l) pages in $out/, $(( $(date +%s) - start )) s"
