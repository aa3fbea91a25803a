#!/usr/bin/env bash
# The main job: set up, then reproduce the paper's case study (Table II beside the paper's
# figures, time series and Figs. 7-8 in out/) and write every figure (Figs. 3, 4, 5, 7, 8).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh plot
.venv/bin/it2fpid reproduce --json out/table2.json --out out "$@"
.venv/bin/it2fpid figures --out out
