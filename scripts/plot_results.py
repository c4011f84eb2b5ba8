#!/usr/bin/python3
"""Figures of a synergy study from its HDF5 archive (layout: docs/archive.md).

    synergy report ARCHIVE --plots OUTDIR [--versus SC] [--ik JT]     (runs this script)

Writes PNG files into OUTDIR:
  fig3_models.png       mean distance per synergy model with min-max range (paper Fig. 3)
  fig4_optimisers.png   each IK optimiser raw (SA) against the chosen model (Fig. 4)
  fig5_speed.png        hand speed over time: captured, SA and the chosen model, four motions (Fig. 5)
  fig6_skeleton.png     captured and synthesised arm at a few frames, side and front views (Fig. 6)
  fig7_generalisation.png  generalisation studies only: own fit vs each transfer scheme, per model
  fig8_critical_difference.png  three models or more: mean ranks with Nemenyi's critical difference
                        (Demšar 2006), one row per optimiser and searcher, from OUTDIR/report.csv
  fig9_speed_pareto.png  with --speed-fidelity: distance against the median |reach peak time error|
                        with its 95% interval per model, held-out reaches where the study has them,
                        one panel per optimiser and searcher, the Pareto front joined, from
                        OUTDIR/speed_fidelity.csv
Fig. 5 plots OUTDIR/speed_series.csv, which `synergy report --plots` writes beside
speed_profiles.csv (per motion, the correlation of each model's hand speed profile with the
captured one and the reach's speed peak): the hand speed profile is defined once, in C++
(core/speed_profile.hpp).

Debian's python3-h5py, python3-matplotlib and python3-numpy live under /usr/bin/python3; use that
interpreter (another python3 may come first on PATH). Figures whose runs are missing are skipped.
"""
import argparse
import csv
import glob
import os
import sys

import h5py
import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PAPER_ORDER = ["SA", "SB", "SC", "SD"]


def model_key(m):
    return (PAPER_ORDER.index(m) if m in PAPER_ORDER else 100, m)


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


class Archive:
    """Runs and motions from a consolidated archive or its .runs folder (or both)."""

    def __init__(self, path):
        self.files = []
        if os.path.isfile(path):
            self.files.append(h5py.File(path, "r"))
        folder = path if os.path.isdir(path) else path + ".runs"
        if os.path.isdir(folder):
            for f in sorted(glob.glob(os.path.join(folder, "*.h5"))):
                self.files.append(h5py.File(f, "r"))
        if not self.files:
            sys.exit(f"plot_results: {path}: no archive file or runs folder")
        self.runs, self.motions = {}, {}
        for f in self.files:
            for rid in f.get("runs", {}):
                self.runs.setdefault(rid, f["runs"][rid])
            for mid in f.get("motions", {}):
                self.motions.setdefault(mid, f["motions"][mid])

    def ok_runs(self, role=""):
        """Successful runs of one role: "" = ordinary fits, "fold" or "transfer" (generalisation)."""
        for rid, g in sorted(self.runs.items()):
            if text(g.attrs["status"]) == "ok" and run_role(g) == role:
                yield rid, g


def cell(g, key, default=None):
    attrs = g["cell"].attrs
    if key not in attrs and default is not None:
        return default
    return text(attrs[key])


def run_role(g):
    return cell(g, "role", "")


def end_effector(motion_group):
    roles = [text(r) for r in motion_group["roles"][()]]
    pos = motion_group["positions"][()]
    return pos[:, roles.index("end_effector"), :], float(motion_group.attrs["rate_hz"])


def fig_models(arc, ik, out):
    by_model = {}
    for _, g in arc.ok_runs():
        if cell(g, "ik") == ik:
            by_model.setdefault(cell(g, "model"), []).append(100 * float(g.attrs["best_distance_m"]))
    if not by_model:
        return None
    models = sorted(by_model, key=model_key)
    means = [np.mean(by_model[m]) for m in models]
    lo = [means[i] - min(by_model[m]) for i, m in enumerate(models)]
    hi = [max(by_model[m]) - means[i] for i, m in enumerate(models)]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.bar(models, means, yerr=[lo, hi], capsize=5, color="#4c72b0")
    ax.set_ylabel("distance to the captured motion (cm)")
    ax.set_title(f"Synergy models ({ik}): mean, min-max over {len(by_model[models[0]])} fits")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def fig_optimisers(arc, versus, out):
    table = {}
    for _, g in arc.ok_runs():
        m = cell(g, "model")
        if m in ("SA", versus):
            table.setdefault(cell(g, "ik"), {}).setdefault(m, []).append(100 * float(g.attrs["best_distance_m"]))
    iks = [ik for ik in sorted(table) if "SA" in table[ik] and versus in table[ik]]
    if not iks:
        return None
    x = np.arange(len(iks))
    fig, ax = plt.subplots(figsize=(5, 3.5))
    raw = [np.mean(table[ik]["SA"]) for ik in iks]
    syn = [np.mean(table[ik][versus]) for ik in iks]
    ax.bar(x - 0.2, raw, 0.4, label="raw IK (SA)", color="#999999")
    ax.bar(x + 0.2, syn, 0.4, label=f"with {versus}", color="#dd8452")
    for i in range(len(iks)):
        ax.text(x[i] + 0.2, syn[i], f"{100 * (1 - syn[i] / raw[i]):+.0f}%".replace("+", "-", 1)
                if syn[i] < raw[i] else f"+{100 * (syn[i] / raw[i] - 1):.0f}%", ha="center", va="bottom")
    ax.set_xticks(x, iks)
    ax.set_ylabel("mean distance (cm)")
    ax.set_title(f"IK optimisers, raw and with {versus}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def synthesis_motion(run_group):
    s = run_group["syntheses"]["0"]
    return text(s.attrs["motion_id"]), s["motion"]


def speed_profiles(outdir, versus):
    """{training_set: {"captured": (t, v), "SA": (t, v), versus: (t, v), "target": ...}} from the
    speed_series.csv that `synergy report --plots` writes: the hand speed profile is defined once,
    in C++ (core/speed_profile.hpp)."""
    path = os.path.join(outdir, "speed_series.csv")
    if not os.path.exists(path):
        return {}
    sets = {}
    with open(path, newline="") as f:
        rows = csv.reader(f)  # RFC 4180: names with commas or quotes are quoted
        next(rows)
        for key, target, curve, _, t, v in rows:
            entry = sets.setdefault(key, {"target": target})
            ts, vs = entry.setdefault(curve, ([], []))
            ts.append(float(t))
            vs.append(float(v))
    return {k: v for k, v in sets.items() if "SA" in v and versus in v and "captured" in v}


def fig_speed(profiles, versus, out):
    if not profiles:
        return None
    # One motion per target where the runs name their targets (the first four targets met).
    keys, seen = [], set()
    for key in sorted(profiles):
        t = profiles[key].get("target", "")
        if t and t in seen:
            continue
        seen.add(t)
        keys.append(key)
    keys = keys[:4]
    fig, axes = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 3), squeeze=False)
    for ax, key in zip(axes[0], keys):
        p = profiles[key]
        ax.plot(*p["captured"], "k-", label="captured")
        ax.plot(*p["SA"], color="#999999", label="SA (raw IK)")
        ax.plot(*p[versus], color="#dd8452", label=versus)
        t = profiles[key].get("target", "")
        ax.set_title(key[:28] + (f" (target {t})" if t and t not in key else ""), fontsize=8)
        ax.set_xlabel("time (s)")
    axes[0][0].set_ylabel("hand speed (m/s)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def fig_skeleton(arc, ik, versus, out):
    for _, g in arc.ok_runs():
        if cell(g, "ik") != ik or cell(g, "model") != versus:
            continue
        mid, motion = synthesis_motion(g)
        if mid not in arc.motions:
            continue
        cap = arc.motions[mid]
        pc, ps = cap["positions"][()], motion["positions"][()]
        n = min(len(pc), len(ps))
        frames = np.linspace(0, n - 1, 5).astype(int)
        fig, axes = plt.subplots(1, 2, figsize=(8, 4))
        for ax, (i, j, name) in zip(axes, [(0, 2, "side view (x forward, z up)"), (1, 2, "front view (y left, z up)")]):
            for k, f in enumerate(frames):
                shade = 0.3 + 0.7 * k / (len(frames) - 1)
                ax.plot(pc[f, :, i], pc[f, :, j], "o-", color=(0, 0, 0, shade), label="captured" if k == 0 else None)
                ax.plot(ps[f, :, i], ps[f, :, j], "s--", color=(0.87, 0.52, 0.32, shade),
                        label=f"synthesised ({versus})" if k == 0 else None)
            ax.set_title(name, fontsize=9)
            ax.set_aspect("equal")
        axes[0].legend(fontsize=7)
        fig.suptitle(f"{mid}: frames {', '.join(map(str, frames))} (darker = later)", fontsize=9)
        fig.tight_layout()
        fig.savefig(out, dpi=120)
        plt.close(fig)
        return out
    return None


def fig_generalisation(arc, ik, out):
    """Per model: the per-motion fit (ceiling) and each transfer scheme, over the held-out motions."""
    own = {}
    for _, g in arc.ok_runs():
        if cell(g, "ik") == ik:
            own[(cell(g, "model"), cell(g, "training_set"))] = 100 * float(g.attrs["best_distance_m"])
    transfers = {}
    for _, g in arc.ok_runs("transfer"):
        if cell(g, "ik") == ik:
            key = (cell(g, "scheme"), cell(g, "model"))
            transfers.setdefault(key, {})[cell(g, "training_set")] = 100 * float(g.attrs["best_distance_m"])
    if not transfers:
        return None
    schemes = sorted({s for s, _ in transfers})
    models = sorted({m for _, m in transfers}, key=model_key)
    rows = ["per-motion fit"] + schemes
    x = np.arange(len(models))
    width = 0.8 / len(rows)
    colours = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3"]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for i, row in enumerate(rows):
        means = []
        for m in models:
            sets = set().union(*[set(transfers.get((s, m), {})) for s in schemes])
            if row == "per-motion fit":
                vals = [own[(m, t)] for t in sets if (m, t) in own]
            else:
                vals = list(transfers.get((row, m), {}).values())
            means.append(np.mean(vals) if vals else np.nan)
        ax.bar(x + (i - (len(rows) - 1) / 2) * width, means, width, label=row.replace("_", " "),
               color=colours[i % len(colours)])
    ax.set_xticks(x, models)
    ax.set_ylabel("mean distance on held-out motions (cm)")
    ax.set_title(f"Generalisation ({ik}): own fit vs transferred parameters")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=min(len(rows), 3), frameon=False)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def rankings(outdir):
    """The `rank` rows of OUTDIR/report.csv (`synergy report --plots` writes it when three models or
    more are ranked): {(ik, searcher): (cd, [(model, mean rank)], alpha)}; the statistics are
    computed once, in C++ (study/report.cpp)."""
    path = os.path.join(outdir, "report.csv")
    if not os.path.exists(path):
        return {}
    out = {}
    header = None
    with open(path, newline="") as f:
        for row in csv.reader(f):
            if not row:
                header = None
                continue
            if row[0] == "table":
                header = row
                continue
            if header is None or row[0] != "rank":
                continue
            r = dict(zip(header, row))
            if r["mean_rank"] == "null":
                continue
            cd = float(r["critical_difference"]) if r["critical_difference"] != "null" else float("nan")
            entry = out.setdefault((r["ik"], r["searcher"]), [cd, [], float(r["alpha"])])
            entry[1].append((r["model"], float(r["mean_rank"])))
    return out


def fig_critical_difference(ranks, out):
    """Demšar's critical-difference diagram: models on an axis of mean ranks, a bar of length CD,
    and thick lines joining the models whose mean ranks differ by less than CD (not shown to
    differ by the Nemenyi test)."""
    if not ranks:
        return None
    keys = sorted(ranks)
    fig, axes = plt.subplots(len(keys), 1, figsize=(6.5, 1.9 * len(keys)), squeeze=False)
    for ax, key in zip(axes[:, 0], keys):
        cd, models, alpha = ranks[key]
        models = sorted(models, key=lambda m: m[1])
        k = len(models)
        ax.set_xlim(0.7, k + 0.3)
        ax.set_ylim(-1.6, 1.0)
        ax.axhline(0, color="black", lw=1)
        for r in range(1, k + 1):
            ax.plot([r, r], [0, 0.08], color="black", lw=1)
            ax.text(r, 0.14, str(r), ha="center", va="bottom", fontsize=7)
        for i, (name, rank) in enumerate(models):
            y = -0.35 - 0.32 * (i % 3)
            ax.plot([rank, rank], [0, y], color="#444444", lw=0.8)
            ax.text(rank, y - 0.05, f"{name} ({rank:.2f})", ha="center", va="top", fontsize=8)
        if np.isfinite(cd):
            ax.plot([1, 1 + cd], [0.65, 0.65], color="#c44e52", lw=2)
            ax.text(1 + cd + 0.05, 0.65, f"CD = {cd:.2f} (Nemenyi, alpha {alpha:g})", ha="left", va="center", fontsize=7)
            # Maximal runs of models (in rank order) spanning less than CD.
            cliques = []
            for i in range(k):
                j = i
                while j + 1 < k and models[j + 1][1] - models[i][1] < cd:
                    j += 1
                if j > i and not any(a <= i and j <= b for a, b in cliques):
                    cliques.append((i, j))
            for n, (i, j) in enumerate(cliques):
                y = -0.12 - 0.1 * n
                ax.plot([models[i][1] - 0.03, models[j][1] + 0.03], [y, y], color="#4c72b0", lw=3, solid_capstyle="round")
        ax.set_title(f"{key[0]} ({key[1]}): mean rank, 1 = smallest distance", fontsize=8, loc="left")
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def speed_fidelity(outdir):
    """The rows of OUTDIR/speed_fidelity.csv (`synergy report --speed-fidelity --plots` writes it)
    for the held-out reaches of the first generalisation scheme, or the fitted reaches when the
    study has no transfers: (reaches, {(ik, searcher): [row, ...]}). The medians, intervals and
    Pareto flags are computed once, in C++ (study/report.cpp)."""
    path = os.path.join(outdir, "speed_fidelity.csv")
    if not os.path.exists(path):
        return None, {}
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    schemes = sorted({r["reaches"] for r in rows if r["reaches"] != "fitted"})
    reaches = schemes[0] if schemes else "fitted"
    panels = {}
    for r in rows:
        if r["reaches"] != reaches or "null" in (r["median_peak_time_abs_error_s"], r["distance_m"]):
            continue
        panels.setdefault((r["ik"], r["searcher"]), []).append(r)
    return reaches, panels


def fig_speed_pareto(fidelity, out):
    """Distance against the median |peak time error| per model, 95% intervals as error bars; the
    models on the Pareto front filled and joined; the issue's targets (0.1 s; SC's distance + 5%)
    dashed."""
    reaches, panels = fidelity
    if not panels:
        return None
    keys = sorted(panels)
    # One colour per model in every panel.
    models = sorted({r["model"] for rows in panels.values() for r in rows}, key=model_key)
    colours = {m: plt.cm.tab10(i % 10) for i, m in enumerate(models)}
    fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.6), squeeze=False)
    for ax, key in zip(axes[0], keys):
        rows = sorted(panels[key], key=lambda r: float(r["distance_m"]))
        for r in rows:
            d = 100 * float(r["distance_m"])
            t = float(r["median_peak_time_abs_error_s"])
            # An interval the report could not form ("null": too few sets) is drawn as none.
            lo, hi = (float(r[c]) if r[c] != "null" else t
                      for c in ("median_peak_time_abs_error_ci95_lo_s", "median_peak_time_abs_error_ci95_hi_s"))
            front = r["pareto"] == "yes"
            colour = colours[r["model"]]
            ax.errorbar([d], [t], yerr=[[t - lo], [hi - t]], fmt="o", color=colour, capsize=3,
                        markerfacecolor=colour if front else "white", label=r["model"] + (" *" if front else ""))
        front = [r for r in rows if r["pareto"] == "yes"]
        if len(front) > 1:
            ax.plot([100 * float(r["distance_m"]) for r in front], [float(r["median_peak_time_abs_error_s"]) for r in front],
                    color="#888888", lw=0.8, zorder=0)
        ax.axhline(0.1, color="#c44e52", ls="--", lw=0.8)
        sc = [r for r in rows if r["model"] == "SC"]
        if sc:
            ax.axvline(105 * float(sc[0]["distance_m"]), color="#c44e52", ls=":", lw=0.8)
        ax.set_xlabel("mean distance d (cm)")
        ax.set_ylabel("median |peak time error| (s), 95% CI")
        ax.set_ylim(bottom=0)
        ax.set_title(f"{key[0]} ({key[1]})", fontsize=9)
        ax.legend(fontsize=7, frameon=False)
    where = "fitted reaches" if reaches == "fitted" else f"held-out reaches ({reaches})"
    fig.suptitle(f"Speed fidelity on {where}: * = Pareto front; dashed: 0.1 s, dotted: SC + 5%", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("archive")
    ap.add_argument("outdir")
    ap.add_argument("--versus", default="SC", help="synergy model compared with raw SA (default SC)")
    ap.add_argument("--ik", default="JT", help="optimiser of the model and speed figures (default JT)")
    a = ap.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    arc = Archive(a.archive)
    written = []
    for f in (fig_models(arc, a.ik, os.path.join(a.outdir, "fig3_models.png")),
              fig_optimisers(arc, a.versus, os.path.join(a.outdir, "fig4_optimisers.png"))):
        if f:
            written.append(f)
    profiles = speed_profiles(a.outdir, a.versus)
    if profiles:
        written.append(fig_speed(profiles, a.versus, os.path.join(a.outdir, "fig5_speed.png")))
    else:
        print("plot_results: no speed_series.csv (written by synergy report --plots): Fig. 5 skipped")
    f = fig_skeleton(arc, a.ik, a.versus, os.path.join(a.outdir, "fig6_skeleton.png"))
    if f:
        written.append(f)
    f = fig_generalisation(arc, a.ik, os.path.join(a.outdir, "fig7_generalisation.png"))
    if f:
        written.append(f)
    f = fig_critical_difference(rankings(a.outdir), os.path.join(a.outdir, "fig8_critical_difference.png"))
    if f:
        written.append(f)
    f = fig_speed_pareto(speed_fidelity(a.outdir), os.path.join(a.outdir, "fig9_speed_pareto.png"))
    if f:
        written.append(f)
    for w in written:
        print("wrote", w)
    if not written:
        sys.exit("plot_results: no runs to plot")


if __name__ == "__main__":
    main()
