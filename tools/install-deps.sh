#!/usr/bin/env bash
# Installs the Debian 12 packages illum builds and tests with (DESIGN.md §2). Idempotent and
# quick when everything is present; uses sudo when not run as root. Never removes a package.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache python3
  libembree-dev libopenimageio-dev openimageio-tools libopenexr-dev libopencolorio-dev
  libtbb-dev libgtest-dev libbenchmark-dev libcli11-dev libfmt-dev libtomlplusplus-dev
  libfast-float-dev libexpat1-dev
  libcpp-httplib-dev fonts-dejavu-core
  libpng-dev libfreetype-dev  # the display module: PNG previews and label text
  zlib1g-dev  # texture checks: a PNG's image data is inflated before it is decoded
  chromium  # headless, for the browser tests of `illum test --report` and `illum lookdev --serve`
  # illum farm slurm's client commands, and the one-node cluster of tools/slurm-local.sh that
  # the farm tests run against (Debian's slurmctld and slurmd services stay inactive without
  # an /etc/slurm/slurm.conf, which nothing here writes).
  slurm-client slurmctld slurmd munge
  # The sanitizer job and the fuzz targets (tools/sanitize.sh, tests/fuzz): clang with its
  # sanitizer and libFuzzer runtimes, llvm-symbolizer for the reports, GNU time for CPU figures.
  clang libclang-rt-14-dev llvm time
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "illum: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "illum: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
