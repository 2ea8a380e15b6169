#!/usr/bin/env bash
# Installs everything bridgecheck needs, and nothing twice:
#  1. Debian packages for weasyprint (pango, harfbuzz-subset, fonts: DejaVu for Latin, Greek and
#     Cyrillic, Noto CJK for Chinese, Japanese and Korean names and notes) and poppler-utils
#     (pdftoppm), only those missing, with apt-get (as root, or through sudo);
#  2. a virtual environment .venv with bridgecheck in editable mode and its test extras,
#     reinstalled only when pyproject.toml changes.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

debs=(libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz0b libharfbuzz-subset0 libfontconfig1 fonts-dejavu-core fonts-noto-cjk poppler-utils)
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for p in "${debs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
if [ "${#missing[@]}" -gt 0 ]; then
  echo "bootstrap: installing Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

py=""
for cand in python3.13 python3.12 python3.11 python3; do
  if command -v "$cand" >/dev/null 2>&1 && "$cand" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    py="$cand"; break
  fi
done
if [ -z "$py" ]; then
  echo "bootstrap: Python >= 3.11 not found; installing Debian's python3 and python3-venv"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq && $sudo apt-get install -y -qq --no-install-recommends python3 python3-venv python3-pip
  py=python3
fi

if [ ! -x .venv/bin/python ]; then
  echo "bootstrap: creating .venv with $py"
  "$py" -m venv .venv || { echo "bootstrap: venv failed; installing python3-venv"; apt-get install -y -qq python3-venv; "$py" -m venv .venv; }
fi

stamp=".venv/.bootstrap-stamp"
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "bootstrap: installing bridgecheck and its dependencies into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".[test,dask,lint]"
  # compile the time-stepping kernel once now (numba caches it on disk), so that the first
  # real run does not pay the one-off compilation
  echo "bootstrap: compiling the time-stepping kernel (once per install)"
  .venv/bin/python -c "from bridgecheck.solvers.kernel import warm_up; warm_up()"
  echo "bootstrap: compiling the moving-load loops (once per install)"
  .venv/bin/python -c "from bridgecheck.solvers.moving_load_kernel import warm_up; warm_up()"
  echo "$want" > "$stamp"
fi
