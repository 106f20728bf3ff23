#!/usr/bin/env bash
# By hand, not in ctest (minutes: pip builds libsonovox and the engine under it from source): a fresh
# virtualenv without system site packages, `pip install ./plugins/python` (scikit-build-core over the top-level
# CMake project; scikit-build-core and numpy from PyPI), then, with no environment variable set,
# `import sonovox; sonovox.Simulator().scan()` from an unrelated folder: the library must be the one pip
# bundled in the venv's sonovox/ folder, and the scan a B-mode view of the liver.
#   tests/install/pip_install.sh [VENV_DIR]      (default: a new temporary folder; PYTHON picks the interpreter)
# The CMake build folder is build-python/ beside build/ (plugins/python/pyproject.toml): a second run rebuilds
# only what changed; ccache is set up as in scripts/build, so objects scripts/build made are reused.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
python=${PYTHON:-/usr/bin/python3}
venv=${1:-$(mktemp -d "${TMPDIR:-/tmp}/sonovox-pip-test.XXXXXX")/venv}
fail() {
  echo "pip install test: FAILED: $*" >&2
  exit 1
}
export CCACHE_DIR=${CCACHE_DIR:-${HOME:-/root}/.cache/ccache}
export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-5G}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
# At most two compile jobs, as scripts/build (SONOVOX_JOBS); scikit-build-core passes this to cmake --build.
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-${SONOVOX_JOBS:-2}}

rm -rf "$venv"
"$python" -m venv "$venv" || fail "$python -m venv $venv"
log=$(dirname "$venv")/pip-install.log
start=$(date +%s)
if ! "$venv/bin/python" -m pip install -v "$root/plugins/python" >"$log" 2>&1; then
  tail -n 80 "$log" >&2
  fail "pip install $root/plugins/python (log: $log)"
fi
echo "pip install test: pip install ./plugins/python took $(($(date +%s) - start)) s (log: $log)" >&2

site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])')
[ -f "$site/sonovox/libsonovox.so" ] || fail "expected the bundled library $site/sonovox/libsonovox.so"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/sonovox-pip-run.XXXXXX")
# No SONOVOX_* (nor LD_LIBRARY_PATH, PYTHONPATH): only what pip installed.
(cd "$scratch" && env -i PATH=/usr/bin:/bin HOME="$scratch" "$venv/bin/python" - "$site" <<'PY') ||
import sys
from pathlib import Path
import sonovox
site = Path(sys.argv[1]).resolve()
lib = Path(sonovox.library_path()).resolve()
assert lib.parent == site / "sonovox", f"libsonovox from {lib}, expected {site / 'sonovox'}"
assert sonovox.version() == sonovox.__version__, (sonovox.version(), sonovox.__version__)
with sonovox.Simulator() as sim:
    image, labels, envelope = sim.scan()
liver = labels == 108
assert image.shape == (512, 512) and labels.shape == image.shape, image.shape
assert liver.sum() > 5000, f"the default view shows the liver ({liver.sum()} px)"
assert (image[labels == 0] == 0).mean() > 0.9, "black outside the fan"
assert 20 < image[liver].mean() < 235 and image[liver].std() > 6, "speckle in the liver"
assert envelope.max() > 0
print(f"pip install test: sonovox {sonovox.version()} from {lib}: scan {image.shape}, liver {liver.sum()} px, "
      f"mean {image[liver].mean():.1f}, sd {image[liver].std():.1f}")
PY
  fail "import sonovox / Simulator().scan() in $venv"
rm -rf "$scratch"
echo "pip install test: passed ($venv)"
