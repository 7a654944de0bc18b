#!/usr/bin/env bash
# Sets everything up, then reproduces the paper: figures, Table 1, the
# convergence study and report.md in results/ (pass --out DIR to change).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh
.venv/bin/taylorik reproduce "$@"
