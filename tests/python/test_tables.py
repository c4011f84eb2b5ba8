"""The archive's tables against the CLI's JSON of the same archive (`synergy report --json`,
`synergy archive list --json`): the same names and the same values, compared generically so a
field the CLI gains fails here until Python has it; the params_* columns; provenance; one
keyword set across load, fit and run_study; __all__."""
import math
import warnings

import numpy as np
import pytest

import synergy
from conftest import SOURCE_DIR, SYNTHETIC, cli_json

QUICK = SOURCE_DIR / "datasets" / "studies" / "synthetic_quick.toml"


@pytest.fixture(scope="module")
def archive(tmp_path_factory):
    """Per-motion fits of SA, SB (warm-started from SA) and SC, two seeds, and leave-one-target-out
    transfers: every report table has rows."""
    out = tmp_path_factory.mktemp("tables") / "tables.h5"
    study = {
        "study": {"name": "tables", "seed": 5},
        "data": {"root": str(SYNTHETIC.parent)},
        "sources": [{"format": "synthetic", "path": SYNTHETIC.name, "subjects": ["P01"], "targets": [1, 4, 9]}],
        "fit": {"grouping": "motion", "budget": 120, "population": 8, "warm_start": "nested"},
        "generalise": {"schemes": ["leave_one_target_out"]},
        "sweep": {"models": ["SA", "SB", "SC"], "ik": ["JT"], "searchers": ["anneal"], "seeds": [1, 2]},
    }
    done = synergy.run_study(study, out=out, threads=2)
    assert done.failed == 0 and done.done == done.total > 0
    return synergy.Archive(out)


def same(a, b) -> bool:
    """Equal values, JSON null and NaN alike; numbers exactly (the JSON keeps 17 digits)."""
    if b is None or (isinstance(b, float) and math.isnan(b)):
        return a is None or (isinstance(a, float) and math.isnan(a))
    if isinstance(b, (bool, np.bool_)) or isinstance(a, (bool, np.bool_)):
        return bool(a) == bool(b)
    if isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def cell_values(df, i):
    return {c: (v.item() if isinstance(v, np.generic) else v) for c, v in df.iloc[i].items()}


def flat(row, prefix=""):
    """The test's own flattening of a JSON row: [lo, hi] -> NAME_lo_UNIT, NAME_hi_UNIT; an object ->
    prefixed columns (a transfer's vs_floor_wilcoxon_p)."""
    out = {}
    for k, v in row.items():
        if isinstance(v, dict):
            out.update(flat(v, f"{prefix}{k}_"))
        elif isinstance(v, list):
            lo, hi = synergy._interval_columns(prefix + k)
            out[lo], out[hi] = v
        else:
            out[prefix + k] = v
    return out


def check_table(name, df, rows):
    assert rows, f"the test archive should give rows in report --json's {name}"
    expected = list(flat(rows[0]))
    assert list(df.columns) == expected, name
    assert len(df) == len(rows), name
    for i, row in enumerate(rows):
        got = cell_values(df, i)
        for k, v in flat(row).items():
            assert same(got[k], v), (name, i, k, got[k], v)


def test_every_report_table_has_the_names_and_values_of_report_json(archive):
    j = cli_json("report", archive.path, "--json")
    tables = archive.report()
    json_tables = [k for k, v in j.items() if isinstance(v, list) and v and isinstance(v[0], dict) and k != "rankings"]
    assert set(synergy._REPORT_TABLES) <= set(j)  # the tables Python names are the CLI's
    # Every table the CLI prints is a DataFrame here, under its Python name or its own; the
    # rankings as two flat tables, one row per ranked model and one per pair.
    names = {k: synergy._REPORT_TABLES.get(k, k) for k in set(json_tables) | set(synergy._REPORT_TABLES)}
    assert set(tables) == set(names.values()) | {"warnings", "rank", "rank_pair"}
    for key, name in names.items():
        check_table(name, tables[name], j[key])
    assert j["rankings"], "the test archive should rank three models or more"
    ranks, pairs = [], []
    for r in j["rankings"]:
        common = {k: v for k, v in r.items() if k not in ("models", "pairs", "df")}
        common["df1"], common["df2"] = r["df"]
        ranks += [{**common, **m} for m in r["models"]]
        pairs += [{"ik": r["ik"], "searcher": r["searcher"], "blocks": r["blocks"], **p} for p in r["pairs"]]
    check_table("rank", tables["rank"], ranks)
    check_table("rank_pair", tables["rank_pair"], pairs)
    assert list(tables["warnings"].columns) == ["warning"]
    assert list(tables["warnings"]["warning"]) == j["warnings"]


def test_runs_have_the_names_and_values_of_archive_list_json(archive):
    j = cli_json("archive", "list", archive.path, "--json")
    runs = archive.runs()
    assert list(runs["run_id"]) == [r["run_id"] for r in j["runs"]]
    for i, r in enumerate(j["runs"]):
        flat = {**{k: v for k, v in r.items() if k != "cell"}, **r["cell"]}
        got = cell_values(runs, i)
        missing = set(flat) - set(got)
        assert not missing, f"archive list --json has {sorted(missing)}, runs() has not"
        for k, v in flat.items():
            assert same(got[k], v), (r["run_id"], k, got[k], v)
    # The old unit-less names are gone: the CLI's names only.
    assert "distance" not in runs.columns and "seconds" not in runs.columns


def test_params_columns_hold_each_runs_parameters_and_nan_where_its_model_has_none(archive):
    runs = archive.runs()
    params = [c for c in runs.columns if c.startswith("params_")]
    names = {m: synergy.model_parameters(m)["names"] for m in ("SA", "SB", "SC")}
    assert set(params) == {"params_" + n for m in names.values() for n in m}
    assert params == sorted(params, key=list(runs.columns).index)  # after the other columns
    assert list(runs.columns)[-len(params):] == params
    for row in runs.itertuples(index=False):
        mine = archive.parameters(row.run_id)
        d = row._asdict()
        for c in params:
            n = c[len("params_"):]
            if n in mine:
                assert d[c] == mine[n], (row.run_id, n)
            else:
                assert math.isnan(d[c]), (row.run_id, n)
    # Models with different parameters: some column is NaN for some run, none is NaN everywhere.
    assert runs[params].isna().any().any() and not runs[params].isna().all().any()


def test_provenance_has_ranks_hosts_cpus_and_the_cli_provenance(archive):
    p = archive.provenance()
    j = cli_json("archive", "list", archive.path, "--json")["provenance"]
    for k, v in j.items():
        assert k in p and same(p[k], v), (k, p.get(k), v)
    assert p["ranks"] == 0 and p["hosts"] == []  # a local study, not MPI
    runs = archive.runs()
    assert p["cpus"] == sorted(set(runs["cpu"]) - {""}) and p["cpus"]
    assert set(runs["rank"]) == {-1}  # a local study: no MPI rank (docs/archive.md)
    assert [c["path"] for c in p["captures"]] and all(len(c["sha256"]) == 64 and c["bytes"] > 0 for c in p["captures"])


def test_fit_takes_the_study_files_selection_names_and_the_old_ones_with_a_warning():
    new = synergy.fit(SYNTHETIC, subjects=["P01"], targets=[4], limit=1, model="SA", budget=60, seed=2)
    with pytest.warns(DeprecationWarning) as seen:
        old = synergy.fit(SYNTHETIC, subject="P01", to="4", limit=1, model="SA", budget=60, seed=2)
    messages = sorted(str(w.message) for w in seen)
    assert [m.split(" is deprecated")[0] for m in messages] == ["fit(subject=...)", "fit(to=...)"], messages
    assert "use subjects=..." in messages[0] and "use targets=..." in messages[1]
    assert all(w.filename == __file__ for w in seen)  # the warning points at the caller's line
    assert old.run_id == new.run_id and old.distance == new.distance
    with pytest.raises(synergy.InputError, match="^subject, subjects: give one of them"):
        synergy.fit(SYNTHETIC, subject="P01", subjects=["P01"], budget=60)
    with pytest.raises(TypeError, match="unexpected keyword argument 'subjet'"):
        synergy.fit(SYNTHETIC, subjet="P01", budget=60)
    # The same names select the same motions in load.
    loaded = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["4"], limit=1)
    assert synergy.fit(loaded, model="SA", budget=60, seed=2).distance == new.distance


def test_targets_as_positions_are_target_positions_with_a_warning():
    m = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["1"], limit=1)[0]
    pos = [[0.3, -0.2, -0.4]]
    new = synergy.fit(m, target_positions=pos, model="SA", budget=60)
    with pytest.warns(DeprecationWarning, match=r"fit\(targets=\.\.\.\) \(k x 3 positions\) is deprecated"):
        old = synergy.fit(m, targets=pos, model="SA", budget=60)
    assert old.distance == new.distance


def test_run_study_limit_keeps_the_first_motions_of_every_source(tmp_path):
    r = synergy.run_study(QUICK, out=tmp_path / "limited.h5", budget=20, limit=2)
    assert r.total == 2 * 3 and r.done == r.total  # two motions x SA, SB, SC


def test_all_names_the_public_api_and_dir_shows_only_it():
    public = {n for n, v in vars(synergy).items()
              if not n.startswith("_") and (callable(v) or isinstance(v, type)) and getattr(v, "__module__", "").startswith("synergy")}
    assert set(synergy.__all__) == public, set(synergy.__all__) ^ public
    assert all(hasattr(synergy, n) for n in synergy.__all__)
    assert not {"np", "os", "Any", "dataclass", "warnings"} & set(dir(synergy))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        exec("from synergy import *", {})
