#!/usr/bin/env bash
# The main job: set up, then print the fuzzy map, its regions and contours for the paper's three
# FOU settings and check the closed form against exact Karnik-Mendel.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh plot
.venv/bin/it2fpid demo "$@"
