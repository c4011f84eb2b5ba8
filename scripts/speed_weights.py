#!/usr/bin/env python3
"""The speed-weight trade-off of docs/results.md, from an archive of
datasets/studies/hugmp_speed_weights.toml (or any study with a [sweep] speed_weights axis).

The training sets (one motion each) are sorted by id and split in half: the first half chooses,
per model, the weight with the smallest mean |reach peak time error| among the weights whose mean
distance is at most --slack (5%) above the distance-only fit (w = 0) on that half; the second half
reports the chosen weight against w = 0. Speeds are the archive's own hand speed profile
(synergy.Motion.hand_speed, core/speed_profile.hpp); the reach's peak is searched up to the frame
the second target begins, as `synergy report --speed-fidelity` does.

    PYTHONPATH=build/python python3 scripts/speed_weights.py out/hugmp_speed_weights.h5 \
        [--figure docs/figures/speed_weights.png] [--csv out/speed_weights.csv]
"""
import argparse
import sys

import numpy as np


def reach_peak(speed, rate, begins):
    end = begins[1] - 1 if len(begins) > 1 and begins[1] > 0 else len(speed) - 1
    f = int(np.argmax(speed[: end + 1]))  # the first maximum, as core speed_peak
    return f / rate, float(speed[f])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("archive")
    ap.add_argument("--slack", type=float, default=0.05, help="distance allowed above w = 0 (fraction)")
    ap.add_argument("--figure", help="PNG of speed profiles on three report motions")
    ap.add_argument("--csv", help="every (model, weight, half) row as CSV")
    args = ap.parse_args()
    import synergy  # noqa: E402 (PYTHONPATH=build/python)

    archive = synergy.Archive(args.archive)
    runs = archive.runs()
    runs = runs[(runs["role"] == "fit") & (runs["status"] == "ok")]
    if runs.empty:
        sys.exit(f"{args.archive}: no successful fits")
    sets = sorted(runs["training_set"].unique())
    half = len(sets) // 2
    choose, report = set(sets[:half]), set(sets[half:])
    rows = []  # (model, weight, set, distance, peak time error, peak speed error, correlation, speed error)
    profiles = {}
    for _, r in runs.iterrows():
        run = archive.run(r["run_id"])
        s = run["syntheses"][0]
        v = s["motion"].hand_speed()
        c = archive.captured(s["motion_id"]).hand_speed()
        n = min(len(v), len(c))
        t_syn, p_syn = reach_peak(v, s["rate_hz"], s["begin_frames"])
        t_cap, p_cap = reach_peak(c, s["rate_hz"], s["begin_frames"])
        corr = float(np.corrcoef(v[:n], c[:n])[0, 1])
        rows.append((r["model"], float(r["speed_weight"]), r["training_set"], float(r["distance"]), t_syn - t_cap,
                     p_syn - p_cap, corr, float(np.mean(np.abs(v[:n] - c[:n])))))
        profiles[(r["model"], float(r["speed_weight"]), r["training_set"])] = (v, c, s["rate_hz"])
    models = sorted({m for m, *_ in rows})
    weights = sorted({w for _, w, *_ in rows})

    def stats(model, w, which):
        sel = [x for x in rows if x[0] == model and x[1] == w and x[2] in which]
        if not sel:
            return None
        a = np.array([x[3:] for x in sel])
        return {"n": len(sel), "d": a[:, 0].mean(), "dt": np.abs(a[:, 1]).mean(), "dt_signed": a[:, 1].mean(),
                "dv": np.abs(a[:, 2]).mean(), "corr": np.nanmean(a[:, 3]), "e": a[:, 4].mean()}

    out_rows = []
    print(f"speed weights: choose on {len(choose)} motions, report on {len(report)} (sorted training set ids)")
    print(f"  {'model':<10} {'w (s)':>6} {'half':<7} {'n':>3} {'d (cm)':>8} {'vs w=0':>8} {'|peak dt|':>10} "
          f"{'peak dt':>9} {'|peak dv|':>10} {'corr':>6} {'e (m/s)':>8}")
    for model in models:
        for name, which in (("choose", choose), ("report", report)):
            base = stats(model, 0.0, which)
            for w in weights:
                s = stats(model, w, which)
                if s is None:
                    continue
                rel = s["d"] / base["d"] - 1 if base else float("nan")
                out_rows.append((model, w, name, s, rel))
                print(f"  {model:<10} {w:>6g} {name:<7} {s['n']:>3} {100 * s['d']:>8.3f} {100 * rel:>+7.1f}% "
                      f"{s['dt']:>9.3f}s {s['dt_signed']:>+8.3f}s {s['dv']:>7.3f}m/s {s['corr']:>6.3f} {s['e']:>8.4f}")
    print("\nchosen on the first half (smallest mean |peak dt| within "
          f"{100 * args.slack:.0f}% of the distance-only fit), reported on the second:")
    chosen = {}
    for model in models:
        base = stats(model, 0.0, choose)
        if base is None:
            continue
        ok = [w for w in weights if stats(model, w, choose)["d"] <= (1 + args.slack) * base["d"]]
        w = min(ok, key=lambda x: stats(model, x, choose)["dt"])
        chosen[model] = w
        r0, rw = stats(model, 0.0, report), stats(model, w, report)
        if r0 is None or rw is None:
            continue
        verdict = "yes" if rw["dt"] < 0.1 and rw["d"] <= (1 + args.slack) * r0["d"] else "no"
        print(f"  {model:<10} w = {w:g} s: |peak dt| {r0['dt']:.3f} -> {rw['dt']:.3f} s, distance "
              f"{100 * r0['d']:.3f} -> {100 * rw['d']:.3f} cm ({100 * (rw['d'] / r0['d'] - 1):+.1f}%); "
              f"under 0.1 s within {100 * args.slack:.0f}%: {verdict}")
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("model,speed_weight_s,half,motions,distance_m,distance_vs_w0,peak_time_abs_error_s,"
                    "peak_time_error_s,peak_speed_abs_error_m_s,correlation,speed_error_m_s\n")
            for model, w, name, s, rel in out_rows:
                f.write(f"{model},{w!r},{name},{s['n']},{s['d']!r},{rel!r},{s['dt']!r},{s['dt_signed']!r},"
                        f"{s['dv']!r},{s['corr']!r},{s['e']!r}\n")
    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        shown = sorted(report)[:3]
        fig, axes = plt.subplots(1, len(shown), figsize=(4.2 * len(shown), 3.2), sharey=True)
        axes = np.atleast_1d(axes)
        sc_w = chosen.get("SC", 0.0)
        for ax, ts in zip(axes, shown):
            curves = [("SC", 0.0, "SC (distance only)"), ("SC", sc_w, f"SC, speed-aware w = {sc_w:g} s"),
                      ("MJ", 0.0, "minimum-jerk target (MJ)"), ("MB-phiMJ", 0.0, "MB-phiMJ")]
            first = True
            for model, w, label in curves:
                if (model, w, ts) not in profiles:
                    continue
                v, c, rate = profiles[(model, w, ts)]
                if first:
                    ax.plot(np.arange(len(c)) / rate, c, "k-", lw=2, label="captured")
                    first = False
                ax.plot(np.arange(len(v)) / rate, v, lw=1.2, label=label)
            ax.set_title(ts, fontsize=8)
            ax.set_xlabel("time (s)")
        axes[0].set_ylabel("hand speed (m/s)")
        axes[-1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=120)
        print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
