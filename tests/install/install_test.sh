#!/usr/bin/env bash
# ctest "install: …": installs a built tree with `cmake --install` into a temporary prefix and uses it the way
# a host project would: the tree's layout (headers, soname chain, RUNPATH, package files), the consumer in
# consumer/ configured with find_package(sonovox CONFIG) and built with pkg-config (each runs a scan of the
# phantom, validation per SONOVOX_VALIDATION), a version the package must refuse, and the installed CLI.
#   tests/install/install_test.sh BUILD_DIR VERSION [LIBDIR]     (LIBDIR: CMAKE_INSTALL_LIBDIR, default lib)
# Environment: CMAKE (cmake to use), CC (C compiler for the pkg-config build), SONOVOX_KEEP_SCRATCH=1 keeps the
# temporary folder (it is kept anyway when a check fails).
set -euo pipefail
build=$(cd "$1" && pwd)
version=$2
libdir=${3:-lib}
source "$(dirname "$0")/lib.sh"

scratch=$(mktemp -d "${TMPDIR:-/tmp}/sonovox-install-test.XXXXXX")
cleanup() {
  local rc=$?
  if [ $rc -eq 0 ] && [ "${SONOVOX_KEEP_SCRATCH:-0}" != 1 ]; then rm -rf "$scratch"; else note "kept $scratch"; fi
}
trap cleanup EXIT
prefix=$scratch/prefix

run_logged "$scratch/install.log" "cmake --install $build --prefix $prefix" \
  "${CMAKE:-cmake}" --install "$build" --prefix "$prefix"
check_tree "$prefix" "$version" "$libdir"

cmake_consumer "$prefix" "$libdir" "$scratch" "$version"
pkgconfig_consumer "$prefix" "$libdir" "$scratch/pc-consumer" "$version"
installed_cli "$prefix" "$scratch"
echo "install test: passed ($prefix)"
