#!/usr/bin/python3
"""Mutation run over archives: bit-flipped run files and consolidated archives, read by synergy.

    scripts/mutate_archives.py --synergy build/apps/synergy --archive study.h5 \\
        --count 2000 --seed 1 --work /tmp/mutations [--legacy old.h5] [--json out.json]
    scripts/mutate_archives.py --synergy build/apps/synergy --make-archive STUDY.toml \\
        --count 60 --seed 1 --work /tmp/mutations      (what CTest runs: archive.mutate_archives)

Builds COUNT cases from the archive's committed run files and its consolidated file (and, with
--legacy, from an archive of format 1 or 2, whose files carry no integrity record), each with 1 to
8 flipped bits after the 512-byte integrity block, in three kinds taken in turn:

  stale     the flipped file as it is (its integrity record no longer matches);
  resealed  the record recomputed after the flips, so the bytes reach libhdf5 and the validation
            layer (what a deliberate forger, or another program's consistent edit, produces);
  legacy    a flipped file of the --legacy archive (no record: parsed in a forked child first).

Each case is a folder CASE.h5.runs/ (a flipped run file beside the archive's intact provenance and
motions) or a flipped CASE.h5, read by `synergy archive list`, `synergy replay` (its first run) and
`synergy archive merge`, each with a 20 s limit. A command's outcome is: read (exit 0), refused
(exit 1 or 2 with one line on stderr), signal (the synergy process itself died of a signal), hang (past
the limit), or other. The run passes when there are no signals, no hangs and no other outcomes;
the summary is printed as JSON. Seeded: the same arguments give the same cases.
"""
import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys

BLOCK = 512
MAGIC = b"synergy-integrity 1\n"


def crc32c_table():
    table = []
    for b in range(256):
        c = b
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


TABLE = crc32c_table()


def crc32c(data):
    c = 0xFFFFFFFF
    t = TABLE
    for byte in data:
        c = (c >> 8) ^ t[(c ^ byte) & 0xFF]
    return c ^ 0xFFFFFFFF


def reseal(data):
    """The integrity record of docs/archive.md, recomputed for `data`."""
    record = MAGIC + b"bytes %d\ncrc32c %08x\n" % (len(data), crc32c(memoryview(data)[BLOCK:]))
    return record + b"\0" * (BLOCK - len(record)) + bytes(data[BLOCK:])


def flip(data, rng, start):
    data = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(start, len(data))
        data[i] ^= 1 << rng.randrange(8)
    return data


ENV = dict(os.environ)
# Under AddressSanitizer: libhdf5's own small leaks on corrupt inputs are not what this run counts.
# Under ASan: a huge allocation that libhdf5 asks for on corrupt metadata returns NULL, as the
# release allocator's does (libhdf5 then fails the read), instead of aborting the process.
ENV["ASAN_OPTIONS"] = ":".join(filter(None, [os.environ.get("ASAN_OPTIONS", ""), "allocator_may_return_null=1"]))
ENV["LSAN_OPTIONS"] = ":".join(filter(None, [os.environ.get("LSAN_OPTIONS", ""), "print_suppressions=0:suppressions=" + os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "tests", "lsan_hdf5.supp")]))


def run(cmd, timeout):
    try:
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=timeout, env=ENV)
    except subprocess.TimeoutExpired:
        return "hang", ""
    err = p.stderr.decode("utf-8", "replace").strip()
    if p.returncode < 0:
        return "signal", f"{-p.returncode} {signal.Signals(-p.returncode).name}: {err[-300:]}"
    if p.returncode == 0:
        return "read", ""
    if p.returncode in (1, 2) and err and len(err.splitlines()) == 1:
        return "refused", err
    return "other", f"exit {p.returncode}: {err[-300:]}"


def keep(folder, name, case, consolidated):
    """Copies a case's input (its flipped archive, or its runs folder) to FOLDER/NAME."""
    os.makedirs(folder, exist_ok=True)
    dst = os.path.join(folder, name)
    if consolidated:
        shutil.copy(case, dst + ".h5")
    else:
        shutil.copytree(case + ".runs", dst + ".h5.runs", dirs_exist_ok=True)


def sources(archive):
    folder = archive + ".runs"
    runs = sorted(os.path.join(folder, n) for n in os.listdir(folder) if n.startswith("run-") and n.endswith(".h5"))
    keep = [os.path.join(folder, n) for n in os.listdir(folder) if not n.startswith(("run-", ".tmp~"))]
    if not runs:
        raise SystemExit(f"{folder}: no committed run files to mutate")
    return runs, keep


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--synergy", required=True)
    ap.add_argument("--archive", help="a study's archive with its .runs folder (format 3)")
    ap.add_argument("--make-archive", metavar="STUDY",
                    help="instead of --archive: sweep STUDY into WORK/source.h5 first, and without --legacy "
                         "make the legacy kind from its files with their integrity records removed")
    ap.add_argument("--legacy", help="an archive of format 1 or 2 with its .runs folder")
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--work", required=True)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--untrusted", action="store_true",
                    help="run synergy with SYNERGY_UNTRUSTED=1 (every file parsed in a child first)")
    ap.add_argument("--json")
    ap.add_argument("--keep", help="copy the inputs of signals, hangs and contained crashes here")
    ap.add_argument("--kinds", default="stale,resealed,legacy", help="which kinds of case, in turn")
    a = ap.parse_args()
    if a.make_archive:
        os.makedirs(a.work, exist_ok=True)
        a.archive = os.path.join(a.work, "source.h5")
        shutil.rmtree(a.archive + ".runs", ignore_errors=True)
        for leftover in (a.archive, a.archive + ".lock"):
            if os.path.exists(leftover):
                os.remove(leftover)
        subprocess.run([a.synergy, "sweep", a.make_archive, "--out", a.archive, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if not a.legacy:
            # Files without an integrity record, as formats 1 and 2 wrote them (fixed-length strings).
            a.legacy = os.path.join(a.work, "stripped.h5")
            shutil.rmtree(a.legacy + ".runs", ignore_errors=True)
            shutil.copytree(a.archive + ".runs", a.legacy + ".runs")
            shutil.copy(a.archive, a.legacy)
            for path in [a.legacy] + [os.path.join(a.legacy + ".runs", n) for n in os.listdir(a.legacy + ".runs")]:
                data = bytearray(open(path, "rb").read())
                data[:BLOCK] = b"\0" * BLOCK
                open(path, "wb").write(data)
    if not a.archive:
        ap.error("give --archive or --make-archive")
    if a.untrusted:
        ENV["SYNERGY_UNTRUSTED"] = "1"
    rng = random.Random(a.seed)
    kinds = [k for k in a.kinds.split(",") if k != "legacy" or a.legacy]
    pools = {"stale": sources(a.archive), "resealed": sources(a.archive)}
    if a.legacy:
        pools["legacy"] = sources(a.legacy)
    archives = {"stale": a.archive, "resealed": a.archive, "legacy": a.legacy}
    os.makedirs(a.work, exist_ok=True)
    summary = {"cases": 0, "by_kind": {}, "outcomes": {}, "contained": {}, "failures": []}
    for i in range(a.count):
        kind = kinds[i % len(kinds)]
        runs, extras = pools[kind]
        case = os.path.join(a.work, f"case{i:05d}.h5")
        shutil.rmtree(case + ".runs", ignore_errors=True)
        if os.path.exists(case):
            os.remove(case)
        consolidated = rng.random() < 0.25  # a quarter flip the consolidated archive instead
        if consolidated:
            src = archives[kind]
            data = open(src, "rb").read()
            start = BLOCK if data[:len(MAGIC)] == MAGIC else 0
            data = flip(data, rng, start)
            open(case, "wb").write(reseal(data) if kind == "resealed" else data)
            run_id = None
        else:
            src = rng.choice(runs)
            os.makedirs(case + ".runs")
            for k in extras:
                shutil.copy(k, case + ".runs")
            data = open(src, "rb").read()
            start = BLOCK if data[:len(MAGIC)] == MAGIC else 0
            data = flip(data, rng, start)
            open(os.path.join(case + ".runs", os.path.basename(src)), "wb").write(
                reseal(data) if kind == "resealed" else data)
            run_id = os.path.basename(src)[4:-3]
        if run_id is None:
            # The first run of the intact archive's folder is also the consolidated file's first.
            run_id = os.path.basename(runs[0])[4:-3]
        commands = [[a.synergy, "archive", "list", case],
                    [a.synergy, "replay", case, run_id],
                    [a.synergy, "archive", "merge", case]]
        summary["cases"] += 1
        by = summary["by_kind"].setdefault(kind, {})
        for cmd in commands:
            outcome, detail = run(cmd, a.timeout)
            name = cmd[1] if cmd[1] != "archive" else cmd[2]
            summary["outcomes"][outcome] = summary["outcomes"].get(outcome, 0) + 1
            by[outcome] = by.get(outcome, 0) + 1
            if outcome == "refused" and ("libhdf5 crashed" in detail or "libhdf5 failed" in detail
                                         or "did not finish" in detail):
                # A libhdf5 crash or hang contained in the forked child: a refusal, counted apart.
                key = "hang_contained" if "did not finish" in detail else "crash_contained"
                summary["contained"][key] = summary["contained"].get(key, 0) + 1
                if a.keep:
                    keep(a.keep, f"contained{i:05d}-{kind}", case, consolidated)
            if outcome in ("signal", "hang", "other"):
                summary["failures"].append({"case": i, "kind": kind, "source": src, "command": name,
                                            "outcome": outcome, "detail": detail})
                if a.keep:
                    keep(a.keep, f"case{i:05d}-{kind}", case, consolidated)
        shutil.rmtree(case + ".runs", ignore_errors=True)
        for leftover in (case, case + ".lock"):
            if os.path.exists(leftover):
                os.remove(leftover)
        if (i + 1) % 100 == 0:
            print(f"{i + 1}/{a.count}: {summary['outcomes']}", file=sys.stderr, flush=True)
    text = json.dumps(summary, indent=1)
    if a.json:
        open(a.json, "w").write(text + "\n")
    print(text)
    bad = sum(summary["outcomes"].get(k, 0) for k in ("signal", "hang", "other"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
