#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, then configures, builds and
# runs tests/install/consumer against it with find_package(softik).
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/install/consumer" -B "$work/build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer"
# The softik executable and its image plugin, where hw/image_io.cc looks for
# it (LIBDIR/softik beside bin/), with every library it needs found.
"$work/prefix/bin/softik" --version >/dev/null
plugin=$(ls "$work"/prefix/lib*/softik/softik_image_io.so)
if ldd "$plugin" | grep -q "not found"; then
  echo "check_install: $plugin has unresolved libraries" >&2
  exit 1
fi
