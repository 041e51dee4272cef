#!/usr/bin/env bash
# Installs the peer renderer used by bench/peer_bench.sh: Mitsuba 3 (PyPI wheel) in a Python
# virtual environment outside the repository, plus Debian's libllvm19 for Dr.Jit's LLVM backend
# and GNU time for the peak-RSS figures. Not part of the build, ctest or CI.
#
# Usage: bash bench/peers/install_mitsuba.sh
#   ILLUM_PEERS_DIR  where the venv goes (default ~/.cache/illum-peers)
#   PYTHON           interpreter that creates the venv (default python3)
#   MITSUBA_VERSION  pip requirement suffix, e.g. "==3.9.1" (default: the newest)
# Idempotent: when everything is there it only checks and prints DRJIT_LIBLLVM_PATH.
set -euo pipefail

PEERS_DIR=${ILLUM_PEERS_DIR:-$HOME/.cache/illum-peers}
VENV=$PEERS_DIR/mitsuba-venv
PYTHON=${PYTHON:-python3}
MITSUBA_VERSION=${MITSUBA_VERSION:-}

need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "install_mitsuba.sh: installing Debian packages needs root (apt-get)" >&2
    exit 1
  fi
}

# Installs a Debian package unless dpkg already has it; runs apt-get update only when apt
# does not know the package yet.
apt_install() {
  local pkg=$1
  if dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    return 0
  fi
  need_root
  if ! apt-cache show "$pkg" >/dev/null 2>&1; then
    echo "== apt-get update (apt does not know $pkg yet)"
    apt-get update -qq
  fi
  echo "== apt-get install $pkg"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$pkg" >/dev/null
}

apt_install libllvm19
if [ ! -x /usr/bin/time ]; then
  apt_install time
fi

LIBLLVM=$(dpkg -L libllvm19 | grep -E '/libLLVM(-19)?\.so(\.[0-9.]+)?$' | while read -r f; do
  # The real file, not a symlink, when dpkg lists both.
  [ -f "$f" ] && readlink -f "$f"
done | sort -u | head -n1)
if [ -z "$LIBLLVM" ]; then
  echo "install_mitsuba.sh: no libLLVM-19 shared library in 'dpkg -L libllvm19'" >&2
  exit 1
fi

if [ ! -x "$VENV/bin/python" ]; then
  echo "== creating $VENV"
  mkdir -p "$PEERS_DIR"
  "$PYTHON" -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c 'import mitsuba, numpy' >/dev/null 2>&1; then
  echo "== pip install mitsuba$MITSUBA_VERSION numpy into $VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check "mitsuba$MITSUBA_VERSION" numpy
fi

# A quick check that the LLVM variant really starts with that library.
if ! DRJIT_LIBLLVM_PATH=$LIBLLVM "$VENV/bin/python" -c \
  'import mitsuba as mi; mi.set_variant("llvm_ad_rgb")' >/dev/null 2>&1; then
  echo "install_mitsuba.sh: mitsuba is installed but variant llvm_ad_rgb does not start with" \
    "$LIBLLVM" >&2
  exit 1
fi

echo "mitsuba $("$VENV/bin/python" -c 'import mitsuba as mi; print(mi.__version__)') in $VENV"
echo "export DRJIT_LIBLLVM_PATH=$LIBLLVM"
