#!/usr/bin/env bash
# Sets a Debian bookworm machine up for taylorik: the Debian packages it builds
# on (compiler included), a virtual environment in .venv, and taylorik built
# from this checkout and installed into it with its test tools.
# Sourced by reproduce.sh and test.sh; safe to run again (skips what is there).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# chromium-headless-shell: the headless browser of the web pages' tests (Playwright drives it; it
# downloads none); chromium, the same release with its window: to look at the pages
packages=(build-essential python3-venv python3-dev libeigen3-dev liborocos-kdl-dev
          liburdfdom-dev libgtest-dev libbenchmark-dev clang-format chromium chromium-headless-shell)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -x .venv/bin/python ]; then
  echo "== creating the virtual environment .venv"
  python3 -m venv .venv
fi
echo "== building and installing taylorik into .venv (about a minute)"
.venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
# the benchmark yardsticks (taylorik._bench) are built for this checkout's venv, not every wheel
.venv/bin/python -m pip install -q --disable-pip-version-check \
  --config-settings=cmake.define.TAYLORIK_BUILD_BENCH_MODULE=ON ".[${TAYLORIK_EXTRAS:-test,bench,dask}]"
