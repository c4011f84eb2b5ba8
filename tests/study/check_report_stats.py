#!/usr/bin/env python3
"""The report's statistics recomputed by an independent implementation, scipy.stats, from the
archive's per-run distances read with h5py (CTest study.report_stats_scipy; docs/study.md
"Statistics").

Runs `synergy sweep STUDY`, then `synergy report --json`, reads every run's cell and distance from
the archive with h5py, values each training set as the mean over its seeds, and checks every
paired comparison (raw IK against the model, each model step, each transfer against its floor and
ceiling), every ranking (Friedman, Iman-Davenport, mean ranks, Nemenyi's critical difference,
pairwise Wilcoxon) and the Holm corrections: p-values, statistics and effect sizes to 1e-9, the
BCa intervals within their Monte-Carlo error at the report's 10^4 resamples (scipy draws 10^5).

  check_report_stats.py --synergy BIN --study STUDY.toml --work DIR

Exit 0 when everything agrees, 1 on a disagreement (each printed), 77 when h5py or scipy is
missing (a failure under CI=true).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

try:
    import h5py
    import numpy as np
    import scipy.stats as st
except ImportError as e:  # pragma: no cover
    if os.environ.get("CI") == "true":
        sys.exit(f"check_report_stats: FAIL: {e} (scripts/setup-debian.sh installs python3-h5py, python3-scipy)")
    print(f"check_report_stats: skipped: {e}")
    sys.exit(77)

failures = []
checked = 0


def close(what, ours, theirs, tol=1e-9):
    """Relative agreement to `tol` (absolute below 1); NaN/None agree with each other only."""
    global checked
    checked += 1
    if ours is None or theirs is None or (isinstance(theirs, float) and math.isnan(theirs)):
        if not (ours is None or (isinstance(ours, float) and math.isnan(ours))) or \
           not (theirs is None or (isinstance(theirs, float) and math.isnan(theirs))):
            failures.append(f"{what}: report {ours}, scipy {theirs}")
        return
    if abs(ours - theirs) > tol * max(1.0, abs(theirs)):
        failures.append(f"{what}: report {ours!r}, scipy {theirs!r}")


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def holm(ps):
    """Holm's step-down adjustment, NaNs left out of the family."""
    idx = [i for i, p in enumerate(ps) if p is not None and not math.isnan(p)]
    order = sorted(idx, key=lambda i: ps[i])
    m = len(order)
    out = [float("nan")] * len(ps)
    running = 0.0
    for j, i in enumerate(order):
        running = max(running, min(1.0, (m - j) * ps[i]))
        out[i] = running
    return out


def wilcoxon(a, b):
    """The report's rule: zero differences dropped; exact when n <= 25 with no ties or zeros,
    otherwise the normal approximation with ties and continuity correction; fewer than 6 pairs: no
    test. Returns (p, rank-biserial) or (None, r)."""
    d = np.asarray(b) - np.asarray(a)
    nz = d[d != 0]
    ranks = st.rankdata(np.abs(nz))
    wp, wm = ranks[nz > 0].sum(), ranks[nz < 0].sum()
    r = (wp - wm) / (wp + wm) if wp + wm > 0 else 0.0
    if len(a) < 6:
        return None, r
    ties = len(np.unique(np.abs(nz))) < len(nz)
    zeros = len(nz) < len(d)
    exact = len(nz) <= 25 and not ties and not zeros
    res = st.wilcoxon(b, a, zero_method="wilcox", correction=True, mode="exact" if exact else "approx")
    return float(res.pvalue), float(r)


def bca(a, b):
    a, b = np.asarray(a), np.asarray(b)
    res = st.bootstrap((a, b), lambda x, y, axis=-1: np.mean(y, axis=axis) / np.mean(x, axis=axis) - 1,
                       paired=True, vectorized=True, n_resamples=100000, method="BCa", random_state=1)
    return 100 * res.confidence_interval.low, 100 * res.confidence_interval.high


def interval(what, ours, a, b):
    """The BCa ends within 6% of the interval's width (Monte-Carlo error at 10^4 resamples)."""
    global checked
    if len(a) < 2:
        return
    lo, hi = bca(a, b)
    width = hi - lo
    checked += 1
    if abs(ours[0] - lo) > 0.06 * width or abs(ours[1] - hi) > 0.06 * width:
        failures.append(f"{what}: report interval {ours}, scipy [{lo}, {hi}]")


def paired_check(what, entry, a, b, p_holm):
    p, r = wilcoxon(a, b)
    close(what + " wilcoxon_p", entry["wilcoxon_p"], p)
    close(what + " p_holm", entry["p_holm"], p_holm)
    close(what + " rank_biserial", entry["rank_biserial"], r)
    interval(what + " change_ci95_percent", entry["change_ci95_percent"], a, b)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--synergy", required=True)
    ap.add_argument("--study", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    archive = os.path.join(a.work, "stats.h5")
    subprocess.run([a.synergy, "sweep", a.study, "--out", archive, "--quiet"], check=True)
    rep = json.loads(subprocess.run([a.synergy, "report", archive, "--json"], check=True,
                                    stdout=subprocess.PIPE).stdout)

    # Per-run distances, from the archive itself.
    fits, transfers = {}, {}
    with h5py.File(archive, "r") as f:
        for rid, g in f["runs"].items():
            if text(g.attrs["status"]) != "ok":
                continue
            c = {k: text(v) for k, v in g["cell"].attrs.items()}
            key = (c["model"], c["ik"], c["searcher"])
            role = c.get("role", "")
            d = float(g.attrs["best_distance_m"])
            if role == "transfer":
                transfers.setdefault((c["scheme"],) + key, {}).setdefault(c["training_set"], []).append(d)
            elif role in ("", "fit"):
                fits.setdefault(key, {}).setdefault(c["training_set"], []).append(d)
    by_set = {k: {s: float(np.mean(v)) for s, v in sets.items()} for k, sets in fits.items()}
    by_transfer = {k: {s: float(np.mean(v)) for s, v in sets.items()} for k, sets in transfers.items()}

    def pairs(x, y):
        common = sorted(set(x) & set(y))
        return [x[s] for s in common], [y[s] for s in common]

    # Raw vs model and model steps: Holm per table and (ik, searcher).
    for table in ("raw_vs_model", "model_sequence"):
        entries = rep[table]
        values = []
        for e in entries:
            va, vb = pairs(by_set[(e["from"], e["ik"], e["searcher"])], by_set[(e["to"], e["ik"], e["searcher"])])
            close(f"{e['label']} paired", e["paired"], len(va))
            values.append((va, vb, wilcoxon(va, vb)[0]))
        for fam in {(e["ik"], e["searcher"]) for e in entries}:
            members = [i for i, e in enumerate(entries) if (e["ik"], e["searcher"]) == fam]
            adjusted = holm([values[i][2] if values[i][2] is not None else float("nan") for i in members])
            for i, p_holm in zip(members, adjusted):
                paired_check(entries[i]["label"], entries[i], values[i][0], values[i][1], p_holm)

    # Transfers against their floor (SA's own fit) and ceiling (the model's own fit).
    ts = rep["transfers"]
    cmp = []
    for t in ts:
        tr = by_transfer[(t["scheme"], t["model"], t["ik"], t["searcher"])]
        ceiling, floor = by_set[(t["model"], t["ik"], t["searcher"])], by_set[("SA", t["ik"], t["searcher"])]
        common = sorted(set(tr) & set(ceiling) & set(floor))
        vt = [tr[s] for s in common]
        cmp.append((t, "vs_floor", [floor[s] for s in common], vt))
        cmp.append((t, "vs_ceiling", [ceiling[s] for s in common], vt))
    for fam in {(t["ik"], t["searcher"]) for t in ts}:
        members = [i for i, c in enumerate(cmp) if (c[0]["ik"], c[0]["searcher"]) == fam]
        ps = [wilcoxon(cmp[i][2], cmp[i][3])[0] for i in members]
        adjusted = holm([p if p is not None else float("nan") for p in ps])
        for i, p_holm in zip(members, adjusted):
            t, side, base, vt = cmp[i]
            paired_check(f"transfer {t['scheme']} {t['model']} {side}", t[side], base, vt, p_holm)

    # Each model's transfers against the previous model's: Holm per (scheme, ik, searcher).
    seq = rep["transfer_sequence"]
    values = []
    for e in seq:
        va, vb = pairs(by_transfer[(e["scheme"], e["from"], e["ik"], e["searcher"])],
                       by_transfer[(e["scheme"], e["to"], e["ik"], e["searcher"])])
        close(f"{e['label']} paired", e["paired"], len(va))
        values.append((va, vb, wilcoxon(va, vb)[0]))
    for fam in {(e["scheme"], e["ik"], e["searcher"]) for e in seq}:
        members = [i for i, e in enumerate(seq) if (e["scheme"], e["ik"], e["searcher"]) == fam]
        adjusted = holm([values[i][2] if values[i][2] is not None else float("nan") for i in members])
        for i, p_holm in zip(members, adjusted):
            paired_check(seq[i]["label"], seq[i], values[i][0], values[i][1], p_holm)
    if not seq or not rep["rankings"] or not rep["transfers"]:
        failures.append("the study gave no transfer steps, rankings or transfers to check")

    # Rankings.
    for r in rep["rankings"]:
        models = [m["model"] for m in r["models"]]
        cols = [by_set[(m, r["ik"], r["searcher"])] for m in models]
        blocks = sorted(set.intersection(*[set(c) for c in cols]))
        close(f"ranking {r['ik']} blocks", r["blocks"], len(blocks))
        v = np.array([[c[s] for c in cols] for s in blocks])
        ranks = np.apply_along_axis(st.rankdata, 1, v).mean(axis=0)
        for m, rank in zip(r["models"], ranks):
            close(f"ranking {r['ik']} mean rank of {m['model']}", m["mean_rank"], float(rank))
        k, n = len(models), len(blocks)
        fr = st.friedmanchisquare(*[v[:, j] for j in range(k)])
        close(f"ranking {r['ik']} friedman_chi2", r["friedman_chi2"], float(fr.statistic))
        close(f"ranking {r['ik']} friedman_p", r["friedman_p"], float(fr.pvalue))
        f = (n - 1) * fr.statistic / (n * (k - 1) - fr.statistic)
        close(f"ranking {r['ik']} iman_davenport_f", r["iman_davenport_f"], float(f))
        close(f"ranking {r['ik']} iman_davenport_p", r["iman_davenport_p"], float(st.f.sf(f, k - 1, (k - 1) * (n - 1))))
        q = st.studentized_range.ppf(1 - rep["alpha"], k, np.inf) / math.sqrt(2)
        close(f"ranking {r['ik']} critical_difference", r["critical_difference"],
              float(q * math.sqrt(k * (k + 1) / (6 * n))), tol=1e-6)  # scipy's ppf is itself ~1e-7
        ps = []
        for pr in r["pairs"]:
            ia, ib = models.index(pr["a"]), models.index(pr["b"])
            ps.append(wilcoxon(v[:, ia], v[:, ib]))
        adjusted = holm([p if p is not None else float("nan") for p, _ in ps])
        for pr, (p, rb), p_holm in zip(r["pairs"], ps, adjusted):
            what = f"ranking {r['ik']} {pr['a']}-{pr['b']}"
            close(what + " wilcoxon_p", pr["wilcoxon_p"], p)
            close(what + " p_holm", pr["p_holm"], p_holm)
            close(what + " rank_biserial", pr["rank_biserial"], rb)

    for line in failures:
        print("check_report_stats: DIFFERS:", line)
    print(f"check_report_stats: {checked} numbers checked against scipy {st.__name__ and __import__('scipy').__version__}, "
          f"{len(failures)} differ")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
