#!/usr/bin/env bash
# Installs the Debian 12 packages volscene builds and tests with, when any is missing.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libglm-dev libglfw3-dev libosmesa6-dev libgl-dev libimgui-dev
  libegl-dev libegl-mesa0  # optional: the EGL headless platform (a GPU without a display)
  libopenimageio-dev openimageio-tools
  zlib1g-dev libbz2-dev
  libfreetype-dev libfontconfig-dev fonts-dejavu-core
  libvolpack1-dev  # optional: the bench sets shear-warp beside VolPack where it is found
  libgtest-dev libgmock-dev libbenchmark-dev
  duktape-dev      # ECMAScript for Script nodes
  libexpat1-dev    # the X3D XML encoding
  libgdcm-dev      # DICOM series
  libcli11-dev     # the command line's argument parser
  clang libclang-rt-14-dev
  xvfb xauth
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
