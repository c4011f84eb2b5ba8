"""Hostile arguments for the public Python API (hypothesis): random types, shapes, NaNs,
infinities, huge and negative sizes. Each example runs in a forked child under a memory limit
(RLIMIT_AS) and a time limit (alarm); the parent fails on a signal, a timeout or an exception other
than InputError, Failure, TypeError or ValueError, and prints the example. Valid values are kept cheap
(tiny budgets, one synthetic motion), so a slow example is a hang, not a legitimate long fit."""
from __future__ import annotations

import math
import re
import os
import resource
import signal
import tempfile
import traceback

import numpy as np
import pytest

from conftest import SOURCE_DIR

try:
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import strategies as st
except ImportError:  # Debian: python3-hypothesis (scripts/setup-debian.sh)
    if os.environ.get("CI") == "true":
        raise
    pytest.skip("hypothesis is not installed (Debian: python3-hypothesis)", allow_module_level=True)

import synergy

SYNTHETIC = SOURCE_DIR / "datasets" / "synthetic_reaching" / "reaching.csv"
MEMORY_LIMIT = 2 << 30  # bytes of address space per example
TIME_LIMIT = 5  # seconds per example
BUILTIN_MODEL = re.compile(r"S[A-D]|MJ|M[ABF]-phi(A|B|C|MJ)")
# A Failure is the work failing cleanly (a fit whose budget is below one generation of its searcher).
ACCEPTED = (synergy.InputError, synergy.Failure, TypeError, ValueError)
EXAMPLES = int(os.environ.get("SYNERGY_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=True,
                suppress_health_check=list(HealthCheck),
                phases=[Phase.explicit, Phase.generate])  # no shrinking: a hang would be retried for minutes

# Any value of any type: the shapes and numbers that break sizes, conversions and loops.
huge = st.sampled_from([-(2**63), -(2**31), -(10**12), -5, -2, -1, 2**31, 2**32, 2**63, 2**64, 10**12, 10**30])
special = st.sampled_from([math.nan, math.inf, -math.inf, -0.0, 1e308, -1e308, 5e-324, 100.7, -2.5, 0.5])
junk = st.one_of(st.none(), st.booleans(), st.text(max_size=8), st.binary(max_size=4),
                 st.lists(st.integers(-3, 3), max_size=3), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
                 st.builds(lambda shape: np.full(shape, np.nan), st.lists(st.integers(0, 3), max_size=3)))
anything = st.one_of(huge, special, junk, st.integers(-10, 10), st.floats(allow_nan=True, allow_infinity=True))


def arg(*valid):
    """A valid value (cheap) or anything at all."""
    return st.one_of(st.sampled_from(valid), anything)


def run_forked(call, example):
    """Runs call() in a forked child under the limits; fails the test on a crash, hang or an
    exception of another kind, naming the example."""
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        code = 0
        try:
            resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
            signal.alarm(TIME_LIMIT)
            call()
        except ACCEPTED:
            code = 0
        except BaseException:  # noqa: BLE001 - the child reports every other exception
            traceback.print_exc()
            code = 3
        os._exit(code)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        sig = signal.Signals(os.WTERMSIG(status)).name
        what = "timed out" if sig == "SIGALRM" else f"killed by {sig}"
        pytest.fail(f"{example}: {what}")
    if os.WEXITSTATUS(status) != 0:
        pytest.fail(f"{example}: raised an exception other than InputError, Failure, TypeError, ValueError (exit "
                    f"{os.WEXITSTATUS(status)})")


@pytest.fixture(scope="module")
def motion():
    return synergy.load(str(SYNTHETIC), format="synthetic", subjects=["P01"], targets=["1"], limit=1)[0]


@settings(FUZZ, max_examples=4 * EXAMPLES)  # the cheapest call, and the one with the most sizes
@given(model=arg("SC", "SA", "MF-phiA", "MB-phiC", "MJ", "MA-phiMJ"), dofs=st.one_of(st.integers(-3, 30), st.integers(-10**6, 10**6), huge, anything))
def test_model_parameters(model, dofs):
    run_forked(lambda: synergy.model_parameters(model, dofs=dofs), f"model_parameters({model!r}, dofs={dofs!r})")


@FUZZ
@given(limit=arg(0, 1, 2), tasks=arg([1], []), targets=arg(["1"], []), fmt=arg("synthetic", None))
def test_load(limit, tasks, targets, fmt):
    run_forked(lambda: synergy.load(str(SYNTHETIC), format=fmt, subjects=["P01"], targets=targets, tasks=tasks,
                                    limit=limit),
               f"load(format={fmt!r}, targets={targets!r}, tasks={tasks!r}, limit={limit!r})")


@FUZZ
@given(budget=arg(1, 5, 20), seed=arg(0, 1, 7), threads=arg(0, 1, 2), population=arg(0, 4),
       model=arg("SA", "SC", "MF-phiA"), theta0=arg(None, [0.0] * 7), targets=arg(None, [[0.3, -0.2, -0.4]]),
       limit=arg(0, 1))
def test_fit(motion, budget, seed, threads, population, model, theta0, targets, limit):
    run_forked(lambda: synergy.fit(motion, budget=budget, seed=seed, threads=threads, population=population,
                                   model=model, theta0=theta0, target_positions=targets, limit=limit),
               f"fit(budget={budget!r}, seed={seed!r}, threads={threads!r}, population={population!r}, "
               f"model={model!r}, theta0={theta0!r}, target_positions={targets!r}, limit={limit!r})")


def tiny_study(seeds, speed_weight, limit):
    return {
        "study": {"name": "fuzz", "seed": 1},
        "data": {"root": str(SYNTHETIC.parent)},
        "sources": [{"format": "synthetic", "path": SYNTHETIC.name, "subjects": ["P01"], "targets": [1],
                     "limit": limit}],
        "fit": {"budget": 5, "population": 4, "speed_weight": speed_weight},
        "sweep": {"models": ["SA"], "ik": ["JT"], "searchers": ["anneal"], "seeds": seeds},
    }


@FUZZ
@given(budget=arg(0, 3, 5), threads=arg(0, 1, 2), interval=arg(0.5, 0.05), seeds=arg([1], [1, 2]),
       speed_weight=arg(0.0, 0.1), limit=arg(1))
def test_run_study(budget, threads, interval, seeds, speed_weight, limit):
    def call():
        with tempfile.TemporaryDirectory() as tmp:
            synergy.run_study(tiny_study(seeds, speed_weight, limit), out=os.path.join(tmp, "a.h5"), budget=budget,
                              threads=threads, progress=lambda d: None, progress_interval=interval)
    run_forked(call, f"run_study(seeds={seeds!r}, speed_weight={speed_weight!r}, limit={limit!r}, budget={budget!r}, "
                     f"threads={threads!r}, progress_interval={interval!r})")


@FUZZ
@given(theta0=arg([0.0] * 7, np.zeros(7)), targets=arg([[0.3, -0.2, -0.4]], np.zeros((1, 3))),
       model=arg("SA", "SC"), params=arg(None), rate=arg(100.0, 50.0), frames=arg(0, 10),
       begin=arg(None, [0]))
def test_synthesize(theta0, targets, model, params, rate, frames, begin):
    run_forked(lambda: synergy.synthesize(synergy.arm_chain(), theta0, targets, model=model, params=params,
                                          rate_hz=rate, frames=frames, begin_frames=begin),
               f"synthesize(theta0={theta0!r}, targets={targets!r}, model={model!r}, params={params!r}, "
               f"rate_hz={rate!r}, frames={frames!r}, begin_frames={begin!r})")


@FUZZ
@given(positions=arg(np.zeros((3, 5, 3))), roles=arg(["clavicle", "shoulder", "elbow", "wrist", "end_effector"]),
       rate=arg(100.0), clavicle=arg(0.17), hand=arg(0.08))
def test_motion_and_chain(positions, roles, rate, clavicle, hand):
    def call():
        m = synergy.Motion(positions, roles, rate_hz=rate)
        synergy.distance(m, m)
        synergy.frame_distances(m, m)
        synergy.arm_chain(clavicle=clavicle, hand=hand)
    run_forked(call, f"Motion({positions!r}, {roles!r}, rate_hz={rate!r}); arm_chain(clavicle={clavicle!r}, "
                     f"hand={hand!r})")


@FUZZ
@given(name=arg("fuzz_model", "SA", "MB-phiC", "a,b", "a/b", "x\ny", "a.b", ""),
       parameters=arg([("g", -1.0, 1.0, 0.0)], []))
def test_register_model(name, parameters):
    def call():
        synergy.register_model(name, parameters, lambda t, n: np.ones(n), lambda t, n: np.ones(n))
        # Registered: the name must be one a run id can hold, and no built-in's.
        assert re.fullmatch(r"[A-Za-z0-9_+-]{1,64}", name) and not BUILTIN_MODEL.fullmatch(name), name
        synergy.model_parameters(name, dofs=7)
    run_forked(call, f"register_model({name!r}, {parameters!r})")
