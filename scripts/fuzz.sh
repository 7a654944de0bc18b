#!/usr/bin/env bash
# Opt-in fuzz job: 10,000 mutated URDFs and random plan() inputs (hypothesis);
# only TaylorIKError subclasses may come out. TAYLORIK_FUZZ_EXAMPLES sets the
# number per test (default 2,500, four tests). Then the hardening classes:
# deeply nested XML, link-graph cycles and two-parent links (URDFError, each
# load in a child process, EXAMPLES/100 and /50) and joint axes near ±z (onepass
# equals KDL, EXAMPLES).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
TAYLORIK_EXTRAS="test,fuzz" source scripts/setup.sh
.venv/bin/python -m pytest tests/fuzz -q -p no:cacheprovider --hypothesis-show-statistics "$@"
