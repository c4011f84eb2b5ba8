"""Fitting from Python: the same numbers as the CLI, the GIL released, Ctrl-C, errors, threads."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import synergy
from conftest import SYNTHETIC, cli, cli_json


def test_fit_equals_the_cli_on_the_same_seed():
    args = ["--motion", str(SYNTHETIC), "--subject", "P01", "--to", "4", "--model", "SC", "--budget", "600",
            "--seed", "3"]
    want = cli_json("fit", *args, "--json")
    got = synergy.fit(SYNTHETIC, subjects="P01", targets="4", model="SC", budget=600, seed=3)
    assert got.distance == want["distance_m"]
    assert list(got.parameters) == want["parameters"]
    assert got.parameter_names == want["parameter_names"]
    assert got.evaluations == want["evaluations"] and got.generations == want["generations"]
    assert got.run_id == "P01_trial4_target4.SC.JT.anneal_adaptive.s3"  # named by the motion it was fitted on
    assert len(got.history) == got.generations + 1
    assert got.history["best"].iloc[-1] == pytest.approx(got.score)
    # The stored synthesis is the best parameters' motion, at the captured motion's length.
    assert got.synthesized[0].frames == got.captured[0].frames
    assert synergy.distance(got.captured[0], got.synthesized[0]) == pytest.approx(got.distance, rel=1e-12)


def test_fit_of_a_hugmp_reach_equals_the_cli(hugmp):
    sel = ["--subject", "S01", "--task", "1", "--repetition", "1", "--kind", "reach", "--limit", "1"]
    want = cli_json("fit", "--motion", str(hugmp), *sel, "--model", "SB", "--searcher", "cmaes", "--budget", "400",
                    "--json")
    got = synergy.fit(hugmp, subjects="S01", tasks=1, repetitions=1, kinds="reach", limit=1, model="SB",
                      searcher="cmaes", budget=400)
    assert got.distance == want["distance_m"] and list(got.parameters) == want["parameters"]
    assert got.pagmo_seed == want["pagmo_seed"]


def test_evaluation_is_chosen_and_reported_like_the_cli():
    args = ["--motion", str(SYNTHETIC), "--subject", "P01", "--to", "9", "--model", "SC", "--budget", "400"]
    for evaluation in ("batched", "scalar"):
        want = cli_json("fit", *args, "--evaluation", evaluation, "--json")
        got = synergy.fit(SYNTHETIC, subjects="P01", targets="9", model="SC", budget=400, evaluation=evaluation)
        assert got.evaluation == want["evaluation"] == evaluation
        assert got.distance == want["distance_m"] and list(got.parameters) == want["parameters"]
        if evaluation == "batched":
            assert got.simd_isa == want["simd_isa"] and got.batch_lanes == want["batch_lanes"] >= 2
            assert got.search_distance == pytest.approx(got.distance, abs=1e-9)
        else:
            assert got.simd_isa == "" and got.batch_lanes == 0 and np.isnan(got.search_distance)
    with pytest.raises(synergy.InputError, match="evaluation: 'simd': must be batched or scalar"):
        synergy.fit(SYNTHETIC, subjects="P01", targets="9", budget=100, evaluation="simd")


def test_loaded_motions_fit_like_their_file():
    m = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["9"])[0]
    from_file = synergy.fit(SYNTHETIC, subjects="P01", targets="9", budget=300)
    from_memory = synergy.fit(m, budget=300)
    assert from_memory.distance == from_file.distance


def test_results_do_not_depend_on_threads():
    one = synergy.fit(SYNTHETIC, subjects="P02", limit=2, model="SD", budget=300, threads=1)
    two = synergy.fit(SYNTHETIC, subjects="P02", limit=2, model="SD", budget=300, threads=2)
    assert one.threads == 1 and two.threads == 2
    assert one.distance == two.distance and list(one.parameters) == list(two.parameters)


def test_the_gil_is_released_during_a_fit():
    ticks = 0
    running = True

    def spin():
        nonlocal ticks
        while running:
            ticks += 1

    t = threading.Thread(target=spin)
    t.start()
    start = time.perf_counter()
    synergy.fit(SYNTHETIC, subjects="P01", limit=2, model="SC", budget=3000, threads=1)
    elapsed = time.perf_counter() - start
    running = False
    t.join()
    # A Python thread starved of the GIL would barely tick; it gets ~10^6 ticks per second.
    assert elapsed > 0.05
    assert ticks > 20000 * elapsed, (ticks, elapsed)


def test_ctrl_c_raises_keyboard_interrupt_within_a_second():
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        synergy.fit(SYNTHETIC, subjects="P01", model="SD", budget=10_000_000)
    assert sent, "the fit ended before the interrupt"
    assert time.perf_counter() - sent[0] < 1.0


def test_errors_carry_the_cli_message_and_its_category(tmp_path):
    with pytest.raises(synergy.InputError) as e:
        synergy.fit(SYNTHETIC, subjects="P01", model="SE", budget=10)
    r = cli("fit", "--motion", str(SYNTHETIC), "--subject", "P01", "--model", "SE", "--budget", "10", check=False)
    assert r.returncode == 2
    assert str(e.value) in r.stderr
    assert isinstance(e.value, ValueError) and isinstance(e.value, synergy.Error)
    with pytest.raises(synergy.InputError, match="budget: 0"):
        synergy.fit(SYNTHETIC, budget=0)
    with pytest.raises(synergy.InputError, match="initial_temprature: unknown option"):
        synergy.fit(SYNTHETIC, subjects="P01", limit=1, budget=10, searcher_options={"initial_temprature": 1})
    with pytest.raises(synergy.InputError, match="selection matches no motion"):
        synergy.fit(SYNTHETIC, subjects="P99", budget=10)


def test_progress_is_reported_and_its_exception_stops_the_fit():
    seen = []
    synergy.fit(SYNTHETIC, subjects="P01", limit=1, budget=200, progress=seen.append)
    assert seen and seen[-1]["done"] == seen[-1]["total"] == 1

    class Stop(Exception):
        pass

    def stop(p):
        raise Stop("from the callback")

    with pytest.raises(Stop):
        synergy.fit(SYNTHETIC, subjects="P01", model="SD", budget=10_000_000, progress=stop)


def test_fit_into_an_archive_and_read_it_back(tmp_path):
    out = tmp_path / "fits.h5"
    a = synergy.fit(SYNTHETIC, subjects="P01", targets="1", budget=200, archive=out)
    b = synergy.fit(SYNTHETIC, subjects="P01", targets="1", budget=200, archive=out)
    assert b.run_id == a.run_id + ".2"
    runs = synergy.Archive(out).runs()
    assert list(runs["run_id"]) == [a.run_id, b.run_id]
    assert list(runs["best_distance_m"]) == [a.distance, b.distance]
