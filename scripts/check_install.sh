#!/usr/bin/env bash
# Installs an already-built build folder into a temporary prefix and uses it as another project
# would: the expected files are there, the installed headers include only installed headers and
# none of the internal ones (cmake/internal_headers.txt) is there, the CMake package carries no
# build-tree paths,
# examples/downstream builds against it with find_package(synergy) and runs a sweep of its own
# model and searcher on the bundled synthetic set, the installed `synergy` replays, reports and
# views that sweep with the plug-in examples/downstream builds (bit for bit), a C++-only project
# (project(NAME CXX)) builds and runs on synergy::core alone, and the installed `synergy` finds the
# installed figure script for `report --plots` and the installed viewer bundle for `view` from
# another folder.
#   scripts/check_install.sh [BUILD_DIR]     (default $SYNERGY_BUILD_DIR or build/)
# SYNERGY_KEEP_INSTALL=1 keeps the temporary folder (its path is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir=$(realpath "${1:-${SYNERGY_BUILD_DIR:-build}}")
start=$(date +%s)
work=$(mktemp -d "${TMPDIR:-/tmp}/synergy_check_install.XXXXXX")
if [[ "${SYNERGY_KEEP_INSTALL:-0}" == 1 ]]; then
  echo "check_install: keeping $work"
else
  trap 'rm -rf "$work"' EXIT
fi
prefix=$work/prefix
fail() {
  echo "check_install: $*" >&2
  exit 1
}

echo "== cmake --install $build_dir --prefix $prefix"
[[ -f "$build_dir/CMakeCache.txt" ]] || fail "$build_dir is not a configured build folder"
cmake --install "$build_dir" --prefix "$prefix" >"$work/install.log"
package_dir=$(dirname "$(find "$prefix" -path '*/cmake/synergy/synergyConfig.cmake' | head -n 1)")
[[ "$package_dir" == "$prefix"/* ]] || fail "no lib*/cmake/synergy/synergyConfig.cmake under $prefix"
for f in bin/synergy include/synergy/build_info.hpp include/synergy/core/chain.hpp \
  include/synergy/core/synergy_model.hpp include/synergy/archive/archive.hpp include/synergy/io/load_motion.hpp include/synergy/prep/retarget.hpp \
  include/synergy/search/searcher.hpp include/synergy/study/sweep.hpp \
  share/synergy/scripts/plot_results.py share/doc/synergy/README.md share/doc/synergy/LICENSE \
  share/doc/synergy/docs/extending.md; do
  [[ -e "$prefix/$f" ]] || fail "missing $prefix/$f"
done
for f in synergyConfig.cmake synergyConfigVersion.cmake synergy_{core,io,archive,prep,search,study,plugin}Targets.cmake; do
  [[ -f "$package_dir/$f" ]] || fail "missing $package_dir/$f"
done
for layer in core io archive prep search study; do
  ls "$package_dir"/../../libsynergy_$layer.a >/dev/null 2>&1 || fail "missing libsynergy_$layer.a"
done
# Public headers only (docs/extending.md, "Public and internal headers"): no internal header is
# installed, and every <synergy/...> an installed header includes is installed, so none is broken
# (a public header that includes an internal one fails here: make the include private or the
# header public). Quoted includes would resolve against the source tree only: none are allowed.
include_dir=$prefix/include
internal=$(sed -n 's/^\([^#[:space:]][^[:space:]]*\).*/\1/p' cmake/internal_headers.txt)
[[ -n "$internal" ]] || fail "cmake/internal_headers.txt lists no header"
for h in $internal; do
  [[ -f "$h" ]] || fail "cmake/internal_headers.txt: $h does not exist"
  [[ ! -e "$include_dir/synergy/$h" ]] || fail "internal header installed: $include_dir/synergy/$h"
done
installed_headers=$(cd "$include_dir" && find synergy -type f | sort)
[[ -n "$installed_headers" ]] || fail "no headers under $include_dir/synergy"
while IFS= read -r f; do
  [[ "$f" == *.hpp ]] || fail "not a header: $include_dir/$f"
done <<<"$installed_headers"
if grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$include_dir/synergy"; then
  fail "installed headers with quoted includes (above): include <synergy/LAYER/NAME.hpp>"
fi
broken=$(cd "$include_dir" && { grep -rnoE '^[[:space:]]*#[[:space:]]*include[[:space:]]*<synergy/[^>]*>' synergy || true; } |
  sed -E 's/^([^:]*:[0-9]+):.*<(synergy\/[^>]*)>$/\1 \2/' | while read -r where target; do
    [[ -f "$target" ]] || echo "  $where: <$target> is not installed"
  done)
[[ -z "$broken" ]] || { echo "$broken" >&2; fail "installed headers include headers that are not installed (above)"; }
echo "check_install: $(wc -l <<<"$installed_headers") headers installed, their includes all installed; $(wc -w <<<"$internal") internal ones not installed"
# The exported targets must point into the prefix only, never at this checkout or its build.
if grep -rn -e "$root" -e "$build_dir" "$package_dir"; then
  fail "the installed CMake package names build-tree paths (above)"
fi

echo "== examples/downstream against the prefix"
# Only the prefix: no user package registry, so a build tree elsewhere cannot stand in for it.
cmake -S examples/downstream -B "$work/downstream" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/downstream_configure.log" ||
  { cat "$work/downstream_configure.log"; fail "examples/downstream does not configure"; }
grep -q "^synergy_DIR:PATH=$package_dir\$" "$work/downstream/CMakeCache.txt" ||
  fail "examples/downstream found another synergy: $(grep '^synergy_DIR' "$work/downstream/CMakeCache.txt")"
cmake --build "$work/downstream" >"$work/downstream_build.log" 2>&1 ||
  { cat "$work/downstream_build.log"; fail "examples/downstream does not build"; }
(cd "$work" && ./downstream/downstream_sweep "$root/datasets/synthetic_reaching/reaching.csv" downstream.h5) \
  | tee "$work/downstream.txt"
for id in P01_trial1_target1.DownstreamRamp.JT.random_local.s1 P01_trial12_target12.SA.JT.anneal.s1; do
  grep -q "^$id .* identical\$" "$work/downstream.txt" || fail "run $id missing or not replayed"
done
grep -q "^downstream: 8 runs, 0 problems" "$work/downstream.txt" || fail "examples/downstream reported problems"

echo "== the installed synergy with examples/downstream's plug-in"
# The runs of the downstream model and searcher, recomputed by the stock tool with the plug-in: the
# same motions bit for bit as downstream_sweep stored, the same distances to the last bit.
installed=$prefix/bin/synergy
plugin=$work/downstream/libdownstream_plugin.so
[[ -f "$plugin" ]] || fail "examples/downstream built no plug-in $plugin"
rc=0
"$installed" replay "$work/downstream.h5" P01_trial1_target1.DownstreamRamp.JT.random_local.s1 >/dev/null 2>"$work/noplugin.txt" || rc=$?
[[ $rc == 2 ]] && grep -q "unknown synergy model 'DownstreamRamp'" "$work/noplugin.txt" ||
  { cat "$work/noplugin.txt"; fail "without the plug-in, replay of a DownstreamRamp run did not fail as expected (exit $rc)"; }
replayed=0
for id in $(awk '$1 ~ /^P01_/ {print $1}' "$work/downstream.txt"); do
  "$installed" --plugin "$plugin" replay "$work/downstream.h5" "$id" --json >"$work/replay.json" 2>"$work/replay.err" ||
    { cat "$work/replay.err"; fail "the installed synergy with the plug-in did not replay $id"; }
  /usr/bin/python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
ok = r["bit_identical"] and r["syntheses"] and all(s["distance_m"] == s["stored_distance_m"] for s in r["syntheses"])
sys.exit(0 if ok else 1)' "$work/replay.json" || { cat "$work/replay.json"; fail "replay of $id with the plug-in differs"; }
  replayed=$((replayed + 1))
done
[[ $replayed == 8 ]] || fail "replayed $replayed downstream runs with the plug-in, expected 8"
SYNERGY_PLUGINS=$plugin "$installed" report "$work/downstream.h5" >"$work/downstream_report.txt" 2>&1 ||
  { cat "$work/downstream_report.txt"; fail "the installed synergy did not report the downstream archive with the plug-in"; }
grep -q DownstreamRamp "$work/downstream_report.txt" || fail "the downstream report names no DownstreamRamp run"
if [[ -f "$prefix/share/synergy/viewer/synergy-viewer.js" ]]; then
  SYNERGY_PLUGINS=$plugin "$installed" view "$work/downstream.h5" --out "$work/downstream.html" >"$work/downstream_view.txt" 2>&1 ||
    { cat "$work/downstream_view.txt"; fail "the installed synergy did not view the downstream archive with the plug-in"; }
  grep -q DownstreamRamp "$work/downstream.html" || fail "the downstream page shows no DownstreamRamp run"
fi
echo "check_install: the installed synergy replayed $replayed downstream runs bit for bit with $plugin, reported them"

echo "== a C++-only project on synergy::core"
# project(NAME CXX): no C compiler, hence no HDF5. With no components asked, the package loads the
# layers that do not need HDF5 and says so; with COMPONENTS core, only core; asking for study fails
# with the message that names C.
mkdir -p "$work/cxx_only_src"
cat >"$work/cxx_only_src/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(cxx_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(DEFINED ASK)
  find_package(synergy 0.1 REQUIRED COMPONENTS ${ASK})
else()
  find_package(synergy 0.1 REQUIRED)
endif()
foreach(t synergy::archive synergy::study)
  if(TARGET ${t})
    message(FATAL_ERROR "${t} was loaded into a C++-only project")
  endif()
endforeach()
if(HDF5_FOUND OR TARGET HDF5::HDF5)
  message(FATAL_ERROR "HDF5 was looked for in a C++-only project")
endif()
add_executable(cxx_only main.cpp)
target_link_libraries(cxx_only PRIVATE synergy::core)
CMAKE
cat >"$work/cxx_only_src/main.cpp" <<'CPP'
#include <cstdio>
#include <synergy/core/chain.hpp>
#include <synergy/core/synergy_model.hpp>
int main() {
  const synergy::Chain arm = synergy::default_arm_chain();
  const auto model = synergy::make_synergy_model("SC");
  std::printf("cxx_only: %s, %d DoFs, SC has %d parameters\n", arm.name().c_str(), arm.num_dofs(),
              model->parameter_count(arm.num_dofs()));
  return arm.num_dofs() > 0 && model->parameter_count(arm.num_dofs()) > 0 ? 0 : 1;
}
CPP
for ask in "" core; do
  dir=$work/cxx_only${ask:+_$ask}
  cmake -S "$work/cxx_only_src" -B "$dir" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
    ${ask:+-DASK=$ask} >"$dir.log" 2>&1 || { cat "$dir.log"; fail "the C++-only project does not configure (components: ${ask:-none})"; }
  [[ -n "$ask" ]] || grep -q "synergy: C is not enabled" "$dir.log" || { cat "$dir.log"; fail "no note that archive and study were left out"; }
  cmake --build "$dir" >"$dir.build.log" 2>&1 || { cat "$dir.build.log"; fail "the C++-only project does not build"; }
  "$dir/cxx_only" || fail "the C++-only project's program failed"
  ! ldd "$dir/cxx_only" | grep -q hdf5 || fail "the C++-only program links HDF5"
done
rc=0
cmake -S "$work/cxx_only_src" -B "$work/cxx_only_study" -DCMAKE_PREFIX_PATH="$prefix" -DASK=study \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/cxx_only_study.log" 2>&1 || rc=$?
[[ $rc != 0 ]] && grep -q "enable C as well as CXX" "$work/cxx_only_study.log" ||
  { cat "$work/cxx_only_study.log"; fail "COMPONENTS study in a C++-only project did not fail with the message naming C"; }

echo "== the installed synergy finds the installed figure script"
# A tiny archive made by the installed tool, then report --plots from a folder that is neither
# the checkout nor the prefix, without SYNERGY_SCRIPTS_DIR.
script=$prefix/share/synergy/scripts/plot_results.py
mkdir -p "$work/elsewhere"
cd "$work/elsewhere"
unset SYNERGY_SCRIPTS_DIR
"$installed" sweep "$root/datasets/studies/synthetic_quick.toml" --out quick.h5 --limit 1 --budget 32 --quiet >sweep.log 2>&1 ||
  { cat sweep.log; fail "the installed synergy sweep failed"; }
# Which script runs: a python3 whose h5py fails on import makes the tool name the script it chose.
mkdir -p fake_python
echo 'raise SystemExit(7)' >fake_python/h5py.py
rc=0
PYTHONPATH=$PWD/fake_python "$installed" report quick.h5 --plots plots_fake >/dev/null 2>err.txt || rc=$?
grep -qF -- "--plots: the figure script $script failed (exit code 7)" err.txt ||
  { cat err.txt; fail "report --plots did not run the installed $script (exit $rc)"; }
if /usr/bin/python3 -c 'import h5py, matplotlib' 2>/dev/null; then
  "$installed" report quick.h5 --plots plots >/dev/null 2>plots.log || { cat plots.log; fail "report --plots failed"; }
  for f in fig3_models fig5_speed fig6_skeleton; do
    [[ -s "plots/$f.png" ]] || fail "report --plots wrote no $f.png"
  done
elif [[ "${CI:-}" == true ]]; then
  fail "CI needs /usr/bin/python3 with h5py and matplotlib (scripts/setup-debian.sh)"
else
  echo "check_install: /usr/bin/python3 lacks h5py or matplotlib: figures not drawn"
fi
# The viewer: the installed tool inlines the installed bundle, whose licence travels with it.
if [[ -f "$build_dir/viewer/synergy-viewer.js" ]]; then
  echo "== the installed synergy view inlines the installed viewer bundle"
  [[ -f "$prefix/share/synergy/viewer/synergy-viewer.js" && -f "$prefix/share/synergy/viewer/LICENSE.three.txt" ]] ||
    fail "the viewer bundle or its licence is not installed under $prefix/share/synergy/viewer"
  unset SYNERGY_VIEWER_DIR
  mv "$build_dir/viewer/synergy-viewer.js" "$work/bundle.moved"
  rc=0
  (cd "$work/elsewhere" && "$installed" view quick.h5 --out quick.html >view.log 2>&1) || rc=$?
  mv "$work/bundle.moved" "$build_dir/viewer/synergy-viewer.js"
  [[ $rc == 0 ]] || { cat "$work/elsewhere/view.log"; fail "the installed synergy view failed"; }
  grep -qF "$(head -c 200 "$prefix/share/synergy/viewer/synergy-viewer.js")" "$work/elsewhere/quick.html" ||
    fail "synergy view did not inline the installed bundle"
elif [[ "${CI:-}" == true ]]; then
  fail "CI needs the viewer bundle ($build_dir/viewer/synergy-viewer.js; scripts/setup-viewer.sh)"
fi
cd "$root"

# ---- The Python package against the prefix -----------------------------------------------------
# Installed under SYNERGY_PYTHON_INSTALL_DIR (default lib/python3/site-packages), importable with
# Debian's python3 from any folder, and fitting the bundled data.
if [[ -d "$build_dir/python/synergy" ]]; then
  site="$prefix/lib/python3/site-packages"
  [[ -f "$site/synergy/__init__.py" && -f "$site/synergy/_synergy.pyi" && -f "$site/synergy/py.typed" ]] ||
    fail "the Python package is not installed under $site"
  (cd "$work" && PYTHONPATH="$site" /usr/bin/python3 -c "
import synergy
assert synergy.__file__.startswith('$site'), synergy.__file__
r = synergy.fit('$root/datasets/synthetic_reaching/reaching.csv', subject='P01', to='1', budget=64, threads=1)
print('check_install: python', synergy.__version__, 'from', synergy.__file__, 'fit', r.run_id, round(r.distance, 4))
") || fail "import synergy from the installed prefix failed"
fi
# ---- end of hook ------------------------------------------------------------------------------

echo "== check_install: ok in $(($(date +%s) - start)) s"
