"""Issue 26's reproductions: arguments that ended the interpreter, hung, or were accepted and wrote
archives the CLI could not resume. Each is now one InputError naming the argument, raised before any
work or allocation; and a Python model takes no built-in name and no name two run ids would share."""
import math
import os

import numpy as np
import pytest

import synergy
from conftest import SOURCE_DIR

QUICK = SOURCE_DIR / "datasets" / "studies" / "synthetic_quick.toml"
SYNTHETIC = SOURCE_DIR / "datasets" / "synthetic_reaching" / "reaching.csv"


@pytest.mark.parametrize("model, dofs", [("SC", -1), ("SC", -2), ("SC", 0), ("MF-phiA", 100000), ("SD", 25)])
def test_a_dof_count_outside_the_chain_limit_is_refused(model, dofs):
    # Before: dofs=-1 aborted (invalid free), -2 a SIGSEGV in ComposedModel::bounds, 100000 allocated
    # until the kernel killed the process.
    with pytest.raises(synergy.InputError, match=rf"^dofs: {dofs}: must be in \[1, 24\]$"):
        synergy.model_parameters(model, dofs=dofs)
    assert len(synergy.model_parameters("MF-phiA", dofs=24)["names"]) == 24 * 24


@pytest.mark.parametrize("kwargs, message", [
    ({"progress_interval": math.nan}, "progress_interval: nan: not a finite number"),  # before: never returned
    ({"progress_interval": -1.0}, "progress_interval: -1: must be in (0, 86400]"),
    ({"budget": 10**12}, "budget: 1000000000000: must be in [1, 1e+09]"),  # before: accepted
    ({"budget": -5}, "budget: -5: must be in [1, 1e+09]"),
    ({"budget": 100.7}, "budget: 100.7: not an integer"),  # before: truncated to 100
    ({"budget": 10**30}, "budget: 1000000000000000000000000000000: must be in [1, 1e+09]"),
    ({"threads": -5}, "threads: -5: must be in [0, 1024]"),  # before: accepted
    ({"threads": True}, "threads: expected an integer, got bool"),
    ({"threads": "2"}, "threads: expected an integer, got str"),
    ({"limit": 2.5}, "limit: 2.5: not an integer"),
    ({"limit": -1}, "limit: -1: must be in [0, 1e+06]"),
])
def test_run_study_checks_its_arguments_before_any_work(tmp_path, kwargs, message):
    out = tmp_path / "a.h5"
    with pytest.raises(synergy.InputError) as e:
        synergy.run_study(QUICK, out=out, progress=lambda d: None, **kwargs)
    assert str(e.value) == message
    assert not out.exists() and not os.path.exists(str(out) + ".runs")


def test_an_integral_float_is_an_integer(tmp_path):
    r = synergy.run_study(QUICK, out=tmp_path / "a.h5", budget=20.0, threads=np.int64(1))
    assert r.done == r.total and r.failed == 0


def test_load_refuses_a_negative_limit_and_a_format_that_is_no_name():
    with pytest.raises(synergy.InputError, match=r"^limit: -1: must be in \[0, 1e\+06\]$"):
        synergy.load(str(SYNTHETIC), limit=-1)
    with pytest.raises(TypeError):
        synergy.load(str(SYNTHETIC), format=3)  # before: RuntimeError "Unable to cast"


@pytest.fixture(scope="module")
def motion():
    return synergy.load(str(SYNTHETIC), format="synthetic", subjects=["P01"], targets=["1"], limit=1)


@pytest.mark.parametrize("kwargs, message", [
    ({"seed": -1}, "seed: -1: must be in [0, 9e+18]"),  # before: a pybind11 TypeError
    ({"seed": 2**64}, "seed: 18446744073709551616: must be in [0, 9e+18]"),
    ({"seed": 1.5}, "seed: 1.5: not an integer"),
    ({"population": math.inf}, "population: inf: not a finite number"),  # before: OverflowError
    ({"limit": -1}, "limit: -1: must be in [0, 1e+06]"),
    ({"budget": 0}, "budget: 0: must be in [1, 1e+09]"),
    ({"budget": 100.7}, "budget: 100.7: not an integer"),
    ({"tasks": [1.5]}, "tasks: expected integers, got 1.5"),
    ({"motion_ids": "19"}, "motion_ids: expected integers, got '19'"),
])
def test_fit_checks_its_arguments(motion, kwargs, message):
    with pytest.raises(synergy.InputError) as e:
        synergy.fit(motion, **{"budget": 20, **kwargs})
    assert str(e.value) == message


def ones(t, n):
    return np.ones(n)


@pytest.mark.parametrize("name", ["SA", "SD", "MJ", "MB-phiC", "MF-phiMJ", "MA-phiA"])
def test_a_python_model_takes_no_built_in_name(name):
    # Before: GAIN-TIME names were accepted and the archive's runs did not replay.
    with pytest.raises(synergy.InputError, match="a built-in name"):
        synergy.register_model(name, [("python_g", -1.0, 1.0, 0.0)], ones, ones)
    assert synergy.model_parameters(name)["names"] != ["python_g"]


@pytest.mark.parametrize("name", ["a,b", "a/b", "a.b", "x\ny", "a b", "", "x" * 65])
def test_a_python_model_name_holds_run_id_characters_only(name):
    # Before: "a,b" and "a/b" made run ids that two models could share.
    with pytest.raises(synergy.InputError) as e:
        synergy.register_model(name, [("g", -1.0, 1.0, 0.0)], ones, ones)
    assert "\n" not in str(e.value)
    assert str(e.value).startswith("register_model: ")


def test_a_python_models_dof_count_is_checked_before_its_callbacks_run():
    calls = []

    def parameters(n):
        calls.append(n)
        return [("python_g", -1.0, 1.0, 0.0)]

    synergy.register_model("ArgumentsPyModel", parameters, lambda p: p[0], lambda p, t: np.ones_like(t))
    try:
        calls.clear()
        with pytest.raises(synergy.InputError, match=r"^dofs: -1: must be in \[1, 24\]$"):
            synergy.model_parameters("ArgumentsPyModel", dofs=-1)
        assert calls == []
    finally:
        synergy.unregister_model("ArgumentsPyModel")
