#!/usr/bin/env bash
# Set up (or refresh) the project's virtualenv in .venv with the package built from source
# (maturin, release profile) and the extras named in $1 (default: test,plot).
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-test,plot}"
# a module built for one CPython version (before the abi3 build) would shadow the abi3 one
rm -f python/it2fpid/_core.cpython-*.so
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[${extras}]"
