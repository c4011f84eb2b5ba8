"""The one mapping from a C++ exception to its Python class (core/errors.hpp, docs/python.md):
bad input is synergy.InputError (a ValueError), a failure synergy.Failure (a RuntimeError), a
broken invariant synergy.InternalError; every one is a synergy.Error."""
import os
import subprocess
import sys

import numpy as np
import pytest

import synergy
from conftest import SYNTHETIC


def test_the_classes_and_their_bases():
    assert issubclass(synergy.InputError, synergy.Error) and issubclass(synergy.InputError, ValueError)
    assert issubclass(synergy.Failure, synergy.Error) and issubclass(synergy.Failure, RuntimeError)
    assert issubclass(synergy.InternalError, synergy.Error)
    assert not issubclass(synergy.InternalError, (ValueError, RuntimeError))
    assert not issubclass(synergy.Failure, ValueError) and not issubclass(synergy.InputError, RuntimeError)


def test_bad_input_of_every_library_type_is_an_input_error(tmp_path):
    with pytest.raises(synergy.InputError, match="SE") as e:  # InputError from the model registry
        synergy.model_parameters("SE")
    assert isinstance(e.value, ValueError) and not isinstance(e.value, synergy.Failure)
    with pytest.raises(synergy.InputError):  # ChainError
        synergy.parse_chain("chain x\njoint s role shoulder offset 0 0 0\n  dof f axis 0 1 zz limits 0 1\n")
    with pytest.raises(synergy.InputError, match="missing.csv"):  # io::IoError
        synergy.load(str(tmp_path / "missing.csv"))
    m = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["1"])[0]
    with pytest.raises(synergy.InputError, match="slice"):  # a bad argument, not a library bug
        m.slice(0, m.frames + 10)
    with pytest.raises(synergy.InputError, match="roles"):
        synergy.Motion(np.zeros((3, 2, 3)), ["shoulder", "knee"])


def test_a_failed_write_is_a_failure_not_bad_input(tmp_path):
    # A child whose files cannot grow (RLIMIT_FSIZE 0, SIGXFSZ ignored: write() fails with EFBIG,
    # as on a full disk): the archive's write is an io::WriteError, which is synergy.Failure.
    script = (
        "import resource, signal, sys, synergy\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (0, resource.RLIM_INFINITY))\n"
        "try:\n"
        f"    synergy.fit({str(SYNTHETIC)!r}, subjects='P01', limit=1, budget=10, threads=1,\n"
        f"                archive={str(tmp_path / 'fit.h5')!r})\n"
        "except synergy.Failure as e:\n"
        "    print('Failure', isinstance(e, RuntimeError), isinstance(e, ValueError), e)\n"
        "except Exception as e:\n"
        "    print('other', type(e).__name__, e)\n"
    )
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    r = subprocess.run([sys.executable, "-B", "-c", script], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Failure True False "), r.stdout + r.stderr
