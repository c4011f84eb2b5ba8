"""A synergy model written in Python: equal to the built-in SC, called once per evaluation,
stored in the archive as tables the CLI replays without Python."""
import numpy as np
import pytest

import synergy
from conftest import SYNTHETIC, cli

N = 7


def sc_parameters(n):
    return [(f"g{i + 1}", -5.0, 5.0, 1.0) for i in range(n)] + [("o", 0.0, 20.0, 0.0), ("s", 1.0, 10.0, 10.0)]


calls = {"gains": 0, "phi": 0}


def sc_gains(p):
    calls["gains"] += 1
    return p[:N]


def sc_phi(p, t):
    calls["phi"] += 1
    o, s = p[N], p[N + 1]
    return 1.0 / (1.0 + np.exp(o - s * t))  # the paper's sig(−s·t + o), one shared sigmoid


@pytest.fixture(autouse=True, scope="module")
def py_sc():
    synergy.register_model("PySC", sc_parameters, sc_gains, sc_phi)
    yield
    assert synergy.unregister_model("PySC")


def test_it_is_registered_with_its_parameters():
    assert "PySC" in synergy.model_names()
    info = synergy.model_parameters("PySC")
    builtin = synergy.model_parameters("SC")
    assert info["names"] == builtin["names"]
    assert list(info["lower"]) == list(builtin["lower"]) and list(info["upper"]) == list(builtin["upper"])


def test_it_synthesises_what_the_builtin_sc_does():
    chain = synergy.arm_chain()
    theta0 = np.radians([0, 0, 10, 10, 0, 80, 0])
    p = np.array([1.5, -0.5, 2.0, 1.0, 0.7, 3.0, -1.0, 4.0, 6.0])
    a = synergy.synthesize(chain, theta0, [0.45, -0.15, 0.05], model="SC", params=p, frames=150)
    before = dict(calls)
    b = synergy.synthesize(chain, theta0, [0.45, -0.15, 0.05], model="PySC", params=p, frames=150)
    assert calls["phi"] - before["phi"] == 1 and calls["gains"] - before["gains"] == 1  # once, not per frame
    assert np.abs(a.positions - b.positions).max() <= 1e-12


def test_a_fit_scores_as_the_builtin_sc_and_calls_python_once_per_evaluation(tmp_path):
    before = calls["phi"]
    out = tmp_path / "py.h5"
    mine = synergy.fit(SYNTHETIC, subjects="P01", targets="12", model="PySC", budget=400, archive=out)
    phi_calls = calls["phi"] - before
    # One call per evaluation, plus the stored synthesis and its tables (never one per frame).
    assert mine.evaluations <= phi_calls <= mine.evaluations + 4
    # The same parameters under the built-in SC give the same motion and distance. (The two fits
    # themselves differ: a run's random streams follow its run id, which names the model.)
    s = synergy.Archive(out).run(mine.run_id)["syntheses"][0]
    sc = synergy.synthesize(s["chain"], s["theta0"], s["targets"], model="SC", params=mine.parameters,
                            rate_hz=s["rate_hz"], frames=s["frames"], begin_frames=s["begin_frames"])
    assert np.abs(sc.positions - mine.synthesized[0].positions).max() <= 1e-12
    assert synergy.distance(sc, mine.captured[0]) == pytest.approx(mine.distance, rel=1e-9)


def test_the_cli_replays_a_python_model_run_from_its_tables(tmp_path):
    out = tmp_path / "py.h5"
    r = synergy.fit(SYNTHETIC, subjects="P01", targets="12", model="PySC", budget=200, archive=out)
    stored = synergy.Archive(out).run(r.run_id)["syntheses"][0]["model_tables"]
    assert stored["gains"].shape == (7, 1) and stored["phi"].shape == (r.captured[0].frames, 1)
    replay = cli("replay", str(out), r.run_id)  # a separate process: PySC is not registered there
    assert "bit-identical" in replay.stdout and "differs" not in replay.stdout, replay.stdout


def test_bad_models_are_refused_with_the_model_named():
    with pytest.raises(synergy.InputError, match="Bad1"):
        synergy.register_model("Bad1", [("g", 1.0, -1.0, 0.0)], lambda p: p[0], lambda p, t: t * 0 + 1)
    synergy.register_model("Bad2", [("g", -5.0, 5.0, 1.0)], lambda p: np.ones(3), lambda p, t: t * 0 + 1)
    try:
        with pytest.raises(synergy.InputError, match="Bad2: gains: shape 3×1"):
            synergy.synthesize(synergy.arm_chain(), np.zeros(7), [0.4, -0.2, 0.0], model="Bad2", frames=10)
    finally:
        synergy.unregister_model("Bad2")
    with pytest.raises(synergy.InputError, match="built-in"):
        synergy.register_model("SC", sc_parameters, sc_gains, sc_phi)


def test_a_python_error_inside_the_model_fails_the_fit_with_its_message():
    def broken(p, t):
        raise ZeroDivisionError("the model broke")

    synergy.register_model("Broken", sc_parameters, sc_gains, broken)
    try:
        with pytest.raises(synergy.Failure, match="the model broke"):
            synergy.fit(SYNTHETIC, subjects="P01", targets="1", model="Broken", budget=50)
    finally:
        synergy.unregister_model("Broken")
