#!/bin/sh
# Installs the Debian 12 packages morsim needs to build, test and package,
# skipping those already installed. Run as root (or through sudo).
set -eu

PACKAGES="
  build-essential cmake ninja-build pkg-config
  libuv1-dev libode-dev libcjson-dev libeigen3-dev libdouble-conversion-dev libembree-dev check
  libtinyobjloader-dev libgeographiclib-dev geographiclib-tools
  libwebsockets-dev libwebsockets-evlib-uv
  libzstd-dev liblz4-dev
  cyclonedds-dev cyclonedds-tools
  clang libclang-rt-14-dev
  python3 python3-pytest python3-venv
  chromium chromium-driver python3-selenium
  debhelper dh-python python3-all python3-setuptools pybuild-plugin-pyproject
  devscripts fakeroot lintian dpkg-dev
  iproute2
"

missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "install-deps: everything is installed"
  exit 0
fi
echo "install-deps: installing$missing"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
