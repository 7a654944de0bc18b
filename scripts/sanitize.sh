#!/usr/bin/env bash
# Builds the C++ tests with AddressSanitizer and UndefinedBehaviorSanitizer
# and runs them; any report fails the run. Sets the machine up first.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
cmake -S . -B build/sanitize -G Ninja -DTAYLORIK_BUILD_TESTS=ON -DTAYLORIK_SANITIZE=ON \
  -DCMAKE_BUILD_TYPE=Debug
cmake --build build/sanitize --parallel 2
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build/sanitize --output-on-failure
