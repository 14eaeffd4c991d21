#!/usr/bin/env bash
# One-time (and idempotent) set-up of a fresh Debian 12 machine for hmpc:
#   1. Debian packages, installed only when missing;
#   2. .venv from the pinned requirements.txt (re-done only when it changes);
#   3. CMake configured in Release with the venv's cmeel.prefix on CMAKE_PREFIX_PATH.
# Called by `make`; safe to run again (a second run does nothing).
set -euo pipefail
cd "$(dirname "$0")/.."

# chromium + chromium-driver: the replay pages' browser tests (tests/viewer);
# ccache: the library's units compiled once for build/ and the Python wheel.
DEB_PACKAGES="cmake g++ make pkg-config libyaml-cpp-dev libcli11-dev nlohmann-json3-dev \
libgtest-dev libgmock-dev libbenchmark-dev python3-venv clang libclang-rt-14-dev \
chromium chromium-driver ccache"

missing=""
for p in $DEB_PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing Debian packages:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

PY=${PYTHON:-python3}
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv from requirements.txt"
  [ -x .venv/bin/python ] || "$PY" -m venv .venv
  .venv/bin/python -m pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi
