#!/usr/bin/env bash
# ctest "install: .deb …": makes the Debian package from a built tree with CPack (what scripts/package does
# after building), checks its control data (name, version, Depends from dpkg-shlibdeps: libvulkan1, OpenVDB,
# a Vulkan driver; the shlibs file of libsonovox.so.MAJOR), unpacks it with dpkg-deb -x and checks the /usr
# tree as install_test.sh checks an installed one: layout, the installed CLI's `sonovox info phantom`, and the
# pkg-config and find_package consumers built against the unpacked tree (a scan each, stripped library).
#   tests/install/deb_test.sh BUILD_DIR VERSION [LIBDIR]     (LIBDIR: CMAKE_INSTALL_LIBDIR, default lib)
# Exit 77 (ctest: skipped) when `file` or dpkg-shlibdeps, which CPack's shlibdeps needs, is missing — a
# failure in CI (CI=true), where scripts/setup installs them.
set -euo pipefail
build=$(cd "$1" && pwd)
version=$2
libdir=${3:-lib}
source "$(dirname "$0")/lib.sh"
for tool in file dpkg-shlibdeps dpkg-deb; do
  if ! command -v "$tool" >/dev/null; then
    if [ "${CI:-}" = "true" ]; then
      echo "install test: FAILED: $tool is missing (scripts/setup installs file and dpkg-dev)" >&2
      exit 1
    fi
    echo "install test: SKIPPED: $tool is missing (apt-get install file dpkg-dev)" >&2
    exit 77
  fi
done

scratch=$(mktemp -d "${TMPDIR:-/tmp}/sonovox-deb-test.XXXXXX")
cleanup() {
  local rc=$?
  if [ $rc -eq 0 ] && [ "${SONOVOX_KEEP_SCRATCH:-0}" != 1 ]; then rm -rf "$scratch"; else note "kept $scratch"; fi
}
trap cleanup EXIT

run_logged "$scratch/cpack.log" "cpack did not make the package" \
  "${CPACK:-cpack}" --config "$build/CPackConfig.cmake" -G DEB -B "$scratch/out"
deb=$scratch/out/sonovox_${version}_$(dpkg --print-architecture).deb
[ -f "$deb" ] || fail "expected $deb; cpack wrote: $(ls "$scratch/out")"

field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = sonovox ] || fail "Package: expected sonovox, found '$(field Package)'"
[ "$(field Version)" = "$version" ] || fail "Version: expected $version, found '$(field Version)'"
depends=$(field Depends)
note "Depends: $depends"
for want in 'libvulkan1' 'libopenvdb[0-9.]*' 'libtbb[0-9]*' 'libpng16-16' 'libstdc\+\+6' 'mesa-vulkan-drivers \| vulkan-icd'; do
  grep -Eq "(^|, )$want( |,|$)" <<<"$depends" || fail "Depends has no '$want': $depends"
done
major=${version%%.*}
shlibs=$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./shlibs 2>/dev/null || true)
grep -q "^libsonovox $major sonovox" <<<"$shlibs" || fail "control shlibs: expected 'libsonovox $major sonovox …', found '$shlibs'"

dpkg-deb -x "$deb" "$scratch/root"
prefix=$scratch/root/usr
check_tree "$prefix" "$version" "$libdir"
file "$prefix/$libdir/libsonovox.so.$version" | grep -q "stripped" && ! file "$prefix/$libdir/libsonovox.so.$version" | grep -q "not stripped" ||
  fail "libsonovox.so.$version in the package is not stripped"
installed_cli "$prefix" "$scratch"
pkgconfig_consumer "$prefix" "$libdir" "$scratch/pc-consumer" "$version"
cmake_consumer "$prefix" "$libdir" "$scratch" "$version"
echo "install test: .deb passed ($(du -h "$deb" | cut -f1) $deb)"
