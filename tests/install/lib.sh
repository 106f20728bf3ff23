# Checks of an installed sonovox tree, shared by install_test.sh (cmake --install) and deb_test.sh (the .deb
# unpacked). Sourced, not run. Every check names what it expected and what it found.
#   check_tree PREFIX VERSION LIBDIR   headers, the library's soname chain, executables' RUNPATH, package files
#   cmake_consumer PREFIX LIBDIR SCRATCH VERSION   configures + builds consumer/ with find_package, runs it
#   pkgconfig_consumer PREFIX LIBDIR OUT VERSION   builds tests/install/consumer/consumer.c with pkg-config and runs it
#   installed_cli PREFIX   `PREFIX/bin/sonovox info phantom --json` from an unrelated folder, env without LD_*

install_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source_root=$(cd "$install_dir/../.." && pwd)

fail() {
  echo "install test: FAILED: $*" >&2
  exit 1
}
note() { echo "install test: $*" >&2; }

# Runs a command with its output in LOG; on failure shows the log and fails with MESSAGE.
run_logged() {
  local log=$1 message=$2
  shift 2
  if ! "$@" >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    fail "$message (command: $*; log: $log)"
  fi
}

check_tree() {
  local prefix=$1 version=$2 libdir=$3
  local major=${version%%.*}
  [ -d "$prefix" ] || fail "no installed tree at $prefix"
  # Every public header of the C ABI and of the engine, at the same path under include/.
  local h rel missing=0
  while IFS= read -r h; do
    rel=${h#"$source_root"/plugins/capi/include/}
    rel=${rel#"$source_root"/engine/include/}
    if [ ! -f "$prefix/include/$rel" ]; then
      echo "  missing header include/$rel" >&2
      missing=$((missing + 1))
    fi
  done < <(find "$source_root/plugins/capi/include" "$source_root/engine/include" -name '*.h')
  [ "$missing" -eq 0 ] || fail "$missing public header(s) not installed under $prefix/include"
  # The engine's headers stand on their own in the installed tree (what they include is installed too):
  # one C++ file including the headers that pull in each stage's GPU structs, on the package's include path.
  local tu
  tu=$(mktemp --suffix=.cpp)
  printf '#include <sonovox/%s>\n' gpu/gpu.h mesh/marching_cubes.h rig/weights.h rig/deformation.h rig/mapping.h \
    render/mesh.h ultrasound/scanner.h session/scan_session.h > "$tu"
  if ! c++ -std=c++20 -fsyntax-only -I"$prefix/include" -I"$prefix/include/sonovox/shared" "$tu" 2> "$tu.err"; then
    head -20 "$tu.err" >&2
    rm -f "$tu" "$tu.err"
    fail "the installed engine headers do not compile on their own (first errors above)"
  fi
  rm -f "$tu" "$tu.err"

  # libsonovox.so -> libsonovox.so.MAJOR -> libsonovox.so.VERSION, soname libsonovox.so.MAJOR.
  local lib=$prefix/$libdir
  [ -f "$lib/libsonovox.so.$version" ] && [ ! -L "$lib/libsonovox.so.$version" ] ||
    fail "expected the real file $lib/libsonovox.so.$version"
  [ "$(readlink "$lib/libsonovox.so.$major")" = "libsonovox.so.$version" ] ||
    fail "expected $lib/libsonovox.so.$major -> libsonovox.so.$version, found '$(readlink "$lib/libsonovox.so.$major" || true)'"
  [ "$(readlink "$lib/libsonovox.so")" = "libsonovox.so.$major" ] ||
    fail "expected $lib/libsonovox.so -> libsonovox.so.$major (the development link), found '$(readlink "$lib/libsonovox.so" || true)'"
  local soname
  soname=$(readelf -d "$lib/libsonovox.so.$version" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
  [ "$soname" = "libsonovox.so.$major" ] || fail "soname of libsonovox.so.$version: expected libsonovox.so.$major, found '$soname'"

  # The executables, and the RUNPATH that finds the installed library from bin/.
  local exe runpath
  for exe in sonovox sonovox-sim; do
    [ -x "$prefix/bin/$exe" ] || fail "expected the executable $prefix/bin/$exe"
    runpath=$(readelf -d "$prefix/bin/$exe" | sed -n 's/.*(\(RUNPATH\|RPATH\)).*\[\(.*\)\]/\2/p')
    [ "$runpath" = "\$ORIGIN/../$libdir" ] || fail "RUNPATH of bin/$exe: expected \$ORIGIN/../$libdir, found '$runpath'"
    if ldd "$prefix/bin/$exe" | grep -q "not found"; then
      ldd "$prefix/bin/$exe" >&2
      fail "bin/$exe: a shared library is not found"
    fi
  done
  if ldd "$lib/libsonovox.so.$version" | grep -q "not found"; then
    fail "libsonovox.so.$version: a shared library is not found"
  fi

  local f
  for f in "$libdir/cmake/sonovox/sonovoxConfig.cmake" "$libdir/cmake/sonovox/sonovoxConfigVersion.cmake" \
           "$libdir/cmake/sonovox/sonovoxTargets.cmake" "$libdir/pkgconfig/sonovox.pc"; do
    [ -f "$prefix/$f" ] || fail "expected $prefix/$f"
  done
  note "tree at $prefix: headers, libsonovox.so.$version (soname libsonovox.so.$major), bin/, CMake package, sonovox.pc"
}

# The consumer must link the library of the tree under test: NEEDED libsonovox.so.MAJOR, resolved in PREFIX.
check_links_installed() {
  local exe=$1 prefix=$2 libdir=$3 major=$4
  readelf -d "$exe" | grep -q "(NEEDED).*\[libsonovox.so.$major\]" ||
    fail "$exe: expected NEEDED libsonovox.so.$major (the soname), found: $(readelf -d "$exe" | grep NEEDED | tr -s ' ' | tr '\n' ' ')"
  local resolved
  resolved=$(ldd "$exe" | sed -n "s/^[[:space:]]*libsonovox.so.$major => \([^ ]*\).*/\1/p")
  [ "$(readlink -f "$resolved")" = "$(readlink -f "$prefix/$libdir/libsonovox.so.$major")" ] ||
    fail "$exe loads libsonovox from '$resolved', expected $prefix/$libdir/libsonovox.so.$major"
}

# find_package(sonovox CONFIG REQUIRED) with CMAKE_PREFIX_PATH=PREFIX only (no package registry, so a build
# tree registered elsewhere cannot stand in for the installed one); then a version the package must refuse.
cmake_consumer() {
  local prefix=$1 libdir=$2 scratch=$3 version=$4
  local major=${version%%.*} cmake=${CMAKE:-cmake}
  local gen=() common found
  command -v ninja >/dev/null && gen=(-G Ninja)
  common=("${gen[@]}" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
          -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo)
  [ -n "${CC:-}" ] && common+=(-DCMAKE_C_COMPILER="$CC")
  run_logged "$scratch/configure.log" "the find_package consumer does not configure against $prefix" \
    "$cmake" -S "$install_dir/consumer" -B "$scratch/cmake-build" "${common[@]}"
  found=$(sed -n 's/^sonovox_DIR:PATH=//p' "$scratch/cmake-build/CMakeCache.txt")
  [ "$(readlink -f "$found")" = "$(readlink -f "$prefix/$libdir/cmake/sonovox")" ] ||
    fail "find_package(sonovox) used '$found', expected $prefix/$libdir/cmake/sonovox"
  run_logged "$scratch/build.log" "the find_package consumer does not build" \
    "$cmake" --build "$scratch/cmake-build"
  check_links_installed "$scratch/cmake-build/consumer" "$prefix" "$libdir" "$major"
  (cd "$scratch" && env -u LD_LIBRARY_PATH "$scratch/cmake-build/consumer") ||
    fail "the find_package consumer's scan failed (exit $?)"
  note "find_package consumer: configured, built, scanned the phantom"

  # sonovoxConfigVersion.cmake: the next major version is not this one.
  if "$cmake" -S "$install_dir/consumer" -B "$scratch/cmake-build-next" "${common[@]}" \
       -DSONOVOX_CONSUMER_WANTS=$((major + 1)) >"$scratch/configure-next.log" 2>&1; then
    fail "find_package(sonovox $((major + 1))) accepted version $version"
  fi
  grep -q "sonovoxConfig.cmake, version: $version" "$scratch/configure-next.log" ||
    fail "find_package(sonovox $((major + 1))) failed, but not by refusing version $version (log: $scratch/configure-next.log)"
  note "find_package(sonovox $((major + 1))) refused, as it should be"
}

pkgconfig_consumer() {
  local prefix=$1 libdir=$2 out=$3 version=$4
  local major=${version%%.*}
  local cc=${CC:-cc}
  export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
  local modversion flags
  modversion=$(pkg-config --modversion sonovox) || fail "pkg-config finds no sonovox in $PKG_CONFIG_PATH"
  [ "$modversion" = "$version" ] || fail "pkg-config --modversion sonovox: expected $version, found $modversion"
  flags=$(pkg-config --cflags --libs sonovox)
  note "pkg-config --cflags --libs sonovox: $flags"
  # shellcheck disable=SC2086  # the flags are words
  run_logged "$out.log" "the pkg-config consumer does not compile or link" \
    "$cc" -std=c99 -pedantic -Werror -Wall -Wextra "-DSONOVOX_EXPECTED_VERSION=\"$modversion\"" \
    "$install_dir/consumer/consumer.c" -o "$out" $flags "-Wl,-rpath,$(pkg-config --variable=libdir sonovox)"
  unset PKG_CONFIG_PATH
  check_links_installed "$out" "$prefix" "$libdir" "$major"
  (cd "$(dirname "$out")" && env -u LD_LIBRARY_PATH "$out") || fail "the pkg-config consumer's scan failed (exit $?)"
  note "pkg-config consumer: built, scanned the phantom"
}

installed_cli() {
  local prefix=$1 scratch=$2
  local json=$scratch/info.json
  (cd "$scratch" && env -u LD_LIBRARY_PATH -u LD_PRELOAD "$prefix/bin/sonovox" info phantom --json >"$json") ||
    fail "$prefix/bin/sonovox info phantom exited $?"
  python3 - "$json" <<'PY' || fail "sonovox info phantom --json from $prefix: unexpected output ($json)"
import json, sys
info = json.load(open(sys.argv[1]))
assert info["active_voxels"] > 1000000, info["active_voxels"]
assert len(info["dims"]) == 3 and min(info["dims"]) > 100, info["dims"]
assert info["voxel_mm"] == 2.0, info["voxel_mm"]
assert len(info["labels"]) > 10, info["labels"]
PY
  note "$prefix/bin/sonovox info phantom: $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["active_voxels"])' "$json") active voxels"
}
