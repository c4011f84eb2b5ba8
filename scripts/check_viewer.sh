#!/usr/bin/env bash
# The browser test of `synergy view` (CTest: viewer.check_viewer). Fits two models on real HuG-MP
# reaches into an archive whose name and one run id are hostile markup, writes its page, reads the
# expectations from the archive with h5py, and drives the page in headless Chromium
# (viewer/test/page_test.mjs).
#   scripts/check_viewer.sh [--archive ARCHIVE] [BUILD_DIR] [OUT_DIR]
# With --archive, the page of that archive is tested instead (its last run against its first),
# which is how docs/results.md's page figures were measured (the figures line at the end).
# Skips (exit 77) where Chromium, Node.js, the viewer's npm packages or ../shared/mocap are
# missing, except under CI (CI=true), where that fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
given=""
if [[ "${1:-}" == --archive ]]; then given="$2"; shift 2; fi
build="$(cd "${1:-$root/build}" && pwd)"
out="${2:-$(mktemp -d)}"
mkdir -p "$out"
synergy="$build/apps/synergy"
mocap="${SYNERGY_MOCAP_DIR:-$root/../shared/mocap}"
chromium="${CHROMIUM:-/usr/bin/chromium}"

skip() {
  if [[ "${CI:-}" == true ]]; then echo "check_viewer: FAIL: $1" >&2; exit 1; fi
  echo "check_viewer: skipped: $1"
  exit 77
}
[[ -x "$chromium" ]] || skip "no Chromium at $chromium (Debian: chromium; scripts/setup-debian.sh)"
command -v node >/dev/null || skip "no Node.js (Debian: nodejs)"
[[ -d "$root/viewer/node_modules/puppeteer-core" ]] || skip "viewer/node_modules missing (scripts/setup-viewer.sh)"
[[ -f "$build/viewer/synergy-viewer.js" ]] || skip "the viewer bundle was not built ($build/viewer/synergy-viewer.js)"
[[ -n "$given" || -f "$mocap/hug_mp/csv/S01_trajs.csv" ]] || skip "no HuG-MP capture at $mocap/hug_mp"
/usr/bin/python3 -c "import h5py" 2>/dev/null || skip "no h5py for /usr/bin/python3 (Debian: python3-h5py)"

# Markup, quotes and an ampersand in the archive's name: the page must show it as text.
if [[ -n "$given" ]]; then
  archive="$given"
else
  archive="$out/q'\"<img src=x onerror=window.__pwned=1>&amp;.h5"
  rm -rf "$archive" "$archive.runs"
  for model in SA SC; do
    "$synergy" fit --motion "$mocap/hug_mp/csv/S01_trajs.csv" --subject S01 --limit 2 --model "$model" \
      --searcher anneal --budget 400 --threads 1 --archive "$archive" >/dev/null
  done
  # A hostile run id too: the SA run renamed (group and run_id attribute) to markup, as an archive
  # edited elsewhere could be. Today's reader accepts it (validate_id is not applied on reading),
  # so the page must keep it text. The consolidated archive alone is read (its .runs/ folder, which
  # still holds the run under its old id, is removed).
  rm -rf "$archive.runs" "$archive.lock"
  /usr/bin/python3 - "$archive" <<'EOF'
import sys
import h5py
with h5py.File(sys.argv[1], "r+") as f:
    hostile = "<img src=x onerror=window.__pwned=1> sa"
    # GROUP.SA.JT.anneal.s1, GROUP naming the two motions (fit-2motions-DIGEST, study/fit.hpp)
    (sa,) = [r for r in f["runs"] if r.endswith(".SA.JT.anneal.s1")]
    f["runs"].move(sa, hostile)
    f["runs"][hostile].attrs["run_id"] = hostile
EOF
fi
page="$out/view.html"
"$synergy" view "$archive" --out "$page" --force  # OUT may be a reused folder

/usr/bin/python3 - "$archive" "$out/expect.json" <<'EOF'
import json, math, os, sys
import h5py
import numpy as np
path, expect = sys.argv[1], sys.argv[2]
text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
finite = lambda v: float(v) if math.isfinite(float(v)) else None
with h5py.File(path, "r") as f:
    runs = sorted(f["runs"].keys())
    run = runs[-1]  # SC: GROUP.SC.… sorts after the hostile id ("<…") or GROUP.SA.…
    s = f["runs"][run]["syntheses"]["0"]
    motion = text(s.attrs["motion_id"])
    # Another run of the same motion to compare with.
    same = [r for r in runs[:-1] if any(text(g.attrs["motion_id"]) == motion for g in f["runs"][r]["syntheses"].values())]
    roles = [text(r) for r in s["motion"]["roles"][()]]
    pos = s["motion"]["positions"][()]
    hand = pos[-1, roles.index("end_effector"), :].tolist()
    # Where the page must open: the first motion id, the run with the lowest distance on it, the
    # frame of the captured hand's peak speed (central differences, as core::end_effector_speed).
    syntheses = [(r, text(g.attrs["motion_id"]), finite(g.attrs["distance_m"])) for r in runs
                 for g in f["runs"][r]["syntheses"].values()]
    first = sorted({m for _, m, _ in syntheses})[0]
    on_first = [(r, d) for r, m, d in syntheses if m == first]
    best = min((d for _, d in on_first if d is not None), default=None)
    best_runs = [r for r, d in on_first if d == best] if best is not None else [on_first[0][0]]
    captured = f["motions"][first]
    p = captured["positions"][()][:, [text(r) for r in captured["roles"][()]].index("end_effector"), :]
    n = len(p)
    a, b = np.maximum(np.arange(n) - 1, 0), np.minimum(np.arange(n) + 1, n - 1)
    speed = np.linalg.norm(p[b] - p[a], axis=1) * float(captured.attrs["rate_hz"]) / np.maximum(b - a, 1)
    # The lowest point the page draws (captured and synthesised): the floor grid must lie below it.
    lows = [float(f["motions"][m]["positions"][()][..., 2].min()) for m in f["motions"]]
    lows += [float(g["motion"]["positions"][()][..., 2].min()) for r in runs for g in f["runs"][r]["syntheses"].values()]
    json.dump({"title": os.path.basename(path), "runs": runs, "run": run, "last_frame": pos.shape[0] - 1,
               "hand": hand, "compare": same[0] if same else None,
               "distances": {r: finite(f["runs"][r].attrs["best_distance_m"]) for r in runs},
               "initial": {"motion": first, "runs": best_runs, "frame": int(np.argmax(speed))},
               "min_z": min(lows)}, open(expect, "w"))
EOF

CHROMIUM="$chromium" node "$root/viewer/test/page_test.mjs" "$page" "$out/expect.json" "$out"
