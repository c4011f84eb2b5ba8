#!/usr/bin/env bash
# The Python package as a user installs it (docs/python.md, "Getting it"): a fresh venv of
# Debian's /usr/bin/python3 with --system-site-packages (Debian's numpy, pandas, pytest), then
# `pip install --no-build-isolation` of the source tree (pyproject.toml, setup.py: the CMake build
# in build-pip/cmake, through ccache), a fit from another folder, the Python tests (tests/python)
# run from that folder against the INSTALLED package (SYNERGY_EXPECT_INSTALLED=1: none from the
# source tree), and `python3 -m build --wheel --no-isolation`, whose wheel must hold the module.
#   scripts/check_pip.sh [BUILD_DIR]     (default $SYNERGY_BUILD_DIR or build/: its CLI, apps/synergy,
#                                         is the one the tests compare the package with)
# Measured on 2 shared cores: 72 s warm (build-pip/ and ccache from an earlier run: the 91 Python
# tests 27 s, the rest pip and the wheel relinking), about 11 min cold (nothing in ccache).
# A missing tool (venv, pip, setuptools, wheel, build, pybind11, pytest) skips it, except under
# CI=true, where it is a failure. SYNERGY_KEEP_PIP=1 keeps the temporary folder.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir=$(realpath "${1:-${SYNERGY_BUILD_DIR:-build}}")
python=${SYNERGY_PYTHON:-/usr/bin/python3}
start=$(date +%s)
fail() {
  echo "check_pip: $*" >&2
  exit 1
}

missing=()
"$python" -c "import venv, ensurepip" 2>/dev/null || missing+=("venv (Debian: python3-venv)")
for m in pip:python3-pip setuptools:python3-setuptools wheel:python3-wheel build:python3-build \
  pybind11:python3-pybind11 pytest:python3-pytest; do
  "$python" -c "import ${m%%:*}" 2>/dev/null || missing+=("${m%%:*} (Debian: ${m#*:})")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  message="check_pip: $python lacks ${missing[*]} (scripts/setup-debian.sh installs them)"
  [[ "${CI:-}" == true ]] && fail "${message#check_pip: }; CI needs them"
  echo "$message: skipped"
  exit 0
fi
[[ -x "$build_dir/apps/synergy" ]] || fail "no CLI at $build_dir/apps/synergy (build the tree first)"

work=$(mktemp -d "${TMPDIR:-/tmp}/synergy_check_pip.XXXXXX")
if [[ "${SYNERGY_KEEP_PIP:-0}" == 1 ]]; then
  echo "check_pip: keeping $work"
else
  trap 'rm -rf "$work"' EXIT
fi
venv=$work/venv
# Nothing of the developer's environment may point the tests at the build tree.
unset PYTHONPATH PYTHONHOME
# Warnings are errors here as in the build folder (CI exports SYNERGY_WERROR=ON): the same
# compiler flags, so ccache serves the libraries that build compiled.
export SYNERGY_PIP_CMAKE_ARGS="${SYNERGY_PIP_CMAKE_ARGS:-} -DSYNERGY_WERROR=${SYNERGY_WERROR:-OFF}"

echo "== a venv of $python with --system-site-packages, pip install --no-build-isolation $root"
"$python" -m venv --system-site-packages "$venv"
if ! "$venv/bin/python" -m pip install --no-build-isolation --no-index --no-cache-dir "$root" >"$work/pip.log" 2>&1; then
  tail -n 40 "$work/pip.log" >&2
  fail "pip install failed (log above)"
fi
cd "$work"
where=$("$venv/bin/python" -c "import synergy; print(synergy.__file__)")
[[ "$where" == "$venv"/* ]] || fail "import synergy from $work found $where, not the venv's package"
version=$("$venv/bin/python" -c "import synergy; print(synergy.__version__)")
expected=$(sed -n 's/^project(synergy VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")
[[ "$version" == "$expected" ]] || fail "installed synergy says version $version, CMakeLists.txt $expected"
echo "   installed synergy $version at ${where%/__init__.py}"

echo "== a fit from another folder with the installed package"
"$venv/bin/python" - "$root/datasets/synthetic_reaching/reaching.csv" <<'EOF'
import sys
import synergy
fit = synergy.fit(sys.argv[1], subjects=["P01"], targets=[1], limit=1, model="SA", budget=200, seed=1)
assert fit.evaluations > 0 and 0 < fit.distance < 1, fit
print(f"   {fit.run_id}: {100 * fit.distance:.2f} cm after {fit.evaluations} evaluations")
EOF

echo "== the Python tests (tests/python) from $work against the installed package"
SYNERGY_EXPECT_INSTALLED=1 SYNERGY_BINARY="$build_dir/apps/synergy" SYNERGY_SOURCE_DIR="$root" MPLBACKEND=Agg \
  "$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/tests/python"

echo "== python3 -m build --wheel --no-isolation"
(cd "$root" && "$venv/bin/python" -m build --wheel --no-isolation --outdir "$work/dist" >"$work/build.log" 2>&1) || {
  tail -n 40 "$work/build.log" >&2
  fail "the wheel did not build (log above)"
}
wheels=("$work"/dist/synergy-"$expected"-*.whl)
[[ -f "${wheels[0]}" ]] || fail "no synergy-$expected-*.whl in $work/dist"
"$venv/bin/python" - "${wheels[0]}" <<'EOF'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
need = ["synergy/__init__.py", "synergy/_tables.py", "synergy/py.typed", "synergy/_synergy.pyi"]
missing = [n for n in need if n not in names] + ([] if any(n.startswith("synergy/_synergy.") and n.endswith(".so") for n in names) else ["synergy/_synergy*.so"])
if missing:
    sys.exit(f"check_pip: {sys.argv[1]} lacks {missing}")
print(f"   {sys.argv[1].rsplit('/', 1)[-1]}: {len(names)} files")
EOF
echo "check_pip: ok ($(($(date +%s) - start)) s)"
