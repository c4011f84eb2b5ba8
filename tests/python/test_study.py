"""Studies from Python: a study file and the same study as a dict, progress, resume, and the
archive's tables against `synergy report --csv`."""
import csv
import io

import numpy as np
import pytest

import synergy
from conftest import SOURCE_DIR, cli

QUICK = SOURCE_DIR / "datasets" / "studies" / "synthetic_quick.toml"


def quick_dict():
    return {
        "study": {"name": "synthetic_quick", "seed": 20261213},
        "data": {"root": str(SOURCE_DIR / "datasets" / "synthetic_reaching")},
        "sources": [{"format": "synthetic", "path": "reaching.csv", "subjects": ["P01"], "targets": [1, 4, 9, 12]}],
        "fit": {"grouping": "motion", "budget": 4000, "population": 16, "warm_start": "nested"},
        "sweep": {"models": ["SA", "SB", "SC"], "ik": ["JT"], "searchers": ["anneal"], "seeds": [1]},
    }


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "quick.h5"
    seen = []
    result = synergy.run_study(QUICK, out=out, budget=150, progress=seen.append, progress_interval=0.05)
    return out, result, seen


def test_a_study_file_runs_with_progress(quick):
    out, result, seen = quick
    assert result.total == result.done == 12 and result.failed == 0
    assert result.archive_path == str(out)
    assert seen[-1]["done"] == 12 and seen[-1]["work_done"] == seen[-1]["work_todo"]


def test_the_same_study_as_a_dict_gives_the_same_runs(quick, tmp_path):
    out, _, _ = quick
    other = tmp_path / "dict.h5"
    synergy.run_study(quick_dict(), out=other, budget=150)
    a, b = synergy.Archive(out).runs(), synergy.Archive(other).runs()
    assert list(a["run_id"]) == list(b["run_id"])
    assert list(a["best_distance_m"]) == list(b["best_distance_m"])


def test_resume_skips_committed_runs_and_refuses_other_settings(quick):
    out, _, _ = quick
    again = synergy.run_study(QUICK, out=out, budget=150, resume=True)
    assert again.skipped == 12 and again.done == 0
    with pytest.raises(synergy.InputError, match="budget"):
        synergy.run_study(QUICK, out=out, budget=151, resume=True)


def test_runs_and_report_match_the_cli_report(quick):
    out, _, _ = quick
    archive = synergy.Archive(out)
    rows = list(csv.DictReader(io.StringIO(cli("report", str(out), "--csv").stdout.split("\n\n")[0])))
    distance = [r for r in rows if r["table"] == "distance"]
    report = archive.report()
    table = report["distance"]
    assert list(table["model"]) == [r["model"] for r in distance]
    assert list(table["mean_m"]) == [float(r["mean_m"]) for r in distance]
    # The runs table gives the same means, computed independently with pandas.
    runs = archive.runs()
    means = runs[runs["role"] == "fit"].groupby("model")["best_distance_m"].mean()
    for r in distance:
        assert means[r["model"]] == pytest.approx(float(r["mean_m"]), rel=1e-12)
    seq = [r for r in rows if r["table"] == "model_sequence"]
    assert list(report["model_sequence"]["change_percent"]) == [float(r["change_percent"]) for r in seq]
    # Nested warm starts (the study file's warm_start = "nested"): SB started from each motion's SA fit.
    section = next(s for s in cli("report", str(out), "--csv").stdout.split("\n\n") if s.startswith("table,larger"))
    nesting = list(csv.DictReader(io.StringIO(section)))
    assert [(r["larger"], r["smaller"]) for r in nesting] == [("SB", "SA")]
    assert list(report["nesting"]["warm"]) == [int(nesting[0]["warm"])] == [4]
    assert list(report["nesting"]["warm_violations"]) == [0]
    assert report["warnings"].empty and list(report["warnings"].columns) == ["warning"]
    sb = runs[runs["model"] == "SB"]
    sa_ids = {(r.training_set): r.run_id for r in runs[runs["model"] == "SA"].itertuples()}
    assert [w for w in sb["warm_start"]] == [sa_ids[t] for t in sb["training_set"]]
    assert (sb["best_distance_m"].to_numpy() <= np.array([float(runs[runs["run_id"] == sa_ids[t]]["best_distance_m"].iloc[0])
                                                   for t in sb["training_set"]])).all()


def test_history_positions_replay(quick):
    out, _, _ = quick
    archive = synergy.Archive(out)
    run_id = archive.run_ids()[0]
    history = archive.history(run_id)
    assert history["evaluations"].is_monotonic_increasing
    assert set(archive.history()["run_id"]) == set(archive.run_ids())
    m = archive.synthesis(run_id)
    pos = archive.positions(run_id)
    assert len(pos) == m.frames * m.points
    last = pos[(pos["frame"] == m.frames - 1) & (pos["role"] == "end_effector")]
    assert np.allclose(last[["x", "y", "z"]].to_numpy()[0], m.positions[-1, -1])
    replay = archive.replay(run_id)
    assert replay["bit_identical"]
    speeds = archive.speed_profiles(run_id)
    assert {"captured", "synthesized"} <= set(speeds.columns)


def test_study_errors_name_the_place(tmp_path):
    study = quick_dict()
    study["fit"]["budget"] = -3
    with pytest.raises(synergy.InputError, match=r"synthetic_quick.toml:\d+: fit.budget: -3"):
        synergy.run_study(study, out=tmp_path / "x.h5")
    with pytest.raises(synergy.InputError, match="no_such.toml"):
        synergy.run_study(tmp_path / "no_such.toml")


def test_study_toml_escapes_strings():
    text = synergy.study_toml({"study": {"name": 'a"b\\c\n'}})
    assert text.splitlines()[1] == r'name = "a\"b\\c\n"'
