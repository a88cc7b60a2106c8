#!/usr/bin/env bash
# Installs what the build needs, and nothing when it is already there:
# Debian packages (apt) and the Python virtual environment .venv with requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(cmake g++ make pkg-config libbullet-dev libeigen3-dev libhdf5-dev libode-dev libgtest-dev libgmock-dev hdf5-tools)
# Only for `make sanitize` (--sanitize: ThreadSanitizer with clang's libomp and Archer; gcc's
# ASan/UBSan come with g++) and `make fuzz` (--fuzz: libFuzzer); llvm for llvm-symbolizer.
for arg in "$@"; do
  case $arg in
  --sanitize) APT_PACKAGES+=(clang-14 libomp-14-dev libclang-rt-14-dev llvm-14) ;;
  --fuzz) APT_PACKAGES+=(clang-14 libclang-rt-14-dev llvm-14) ;;
  *) echo "setup: unknown option $arg (--sanitize, --fuzz)" >&2; exit 2 ;;
  esac
done
PYTHON=${PYTHON:-python3}

# Debian packages: install only the missing ones (apt-get update first, once).
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The Python headers and venv module, when the interpreter is Debian's own.
if ! "$PYTHON" -c "import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()['include'], 'Python.h')))"; then
  missing+=(python3-dev)
fi
if ! "$PYTHON" -c "import venv, ensurepip" 2>/dev/null; then missing+=(python3-venv); fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# Python virtual environment, refreshed only when requirements.txt changed.
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$PYTHON" -m venv .venv
fi
if [ ! -f .venv/.requirements.stamp ] || ! cmp -s requirements.txt .venv/.requirements.stamp; then
  echo "setup: installing Python packages into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -r requirements.txt
  cp requirements.txt .venv/.requirements.stamp
fi
