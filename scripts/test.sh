#!/usr/bin/env bash
# Sets everything up, then runs all tests: the C++ GoogleTest suite (CTest)
# and the Python suite (pytest). Exits non-zero if either fails.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh

export PATH="$PWD/.venv/bin:$PATH"   # cmake and ninja from the test extra
echo "== building the C++ tests"
mkdir -p build
log=build/cpp-tests.log
cmake -S . -B build/cpp-tests -G Ninja -DTAYLORIK_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build build/cpp-tests --parallel 2 >> "$log" 2>&1 || { cat "$log"; exit 1; }

status=0
echo "== lint and format (ruff for Python, clang-format for C++)"
.venv/bin/ruff check python tests benchmarks || status=1
.venv/bin/ruff format --check python tests benchmarks || status=1
git ls-files '*.cpp' '*.hpp' 2>/dev/null | xargs clang-format --dry-run -Werror || status=1
echo "== C++ tests (ctest)"
ctest --test-dir build/cpp-tests --output-on-failure || status=1
echo "== Python tests (pytest)"
export TAYLORIK_REQUIRE_BROWSER=1   # setup.sh installed chromium and playwright: the browser tests run
.venv/bin/python -m pytest tests/python "$@" || status=1
exit $status
