"""Fixtures of the Python package's tests.

They test whichever `synergy` the interpreter imports: CTest (tests/python/CMakeLists.txt) puts the
build tree's package first (PYTHONPATH=build/python); scripts/check_pip.sh runs them from another
folder against the package pip installed, with SYNERGY_EXPECT_INSTALLED=1, under which a package
imported from the source tree (a stray PYTHONPATH) fails the session.

Tests that need the shared captures (../shared/mocap) skip cleanly without them, except under CI
(CI=true), where a skip for a missing dataset or tool is a failure."""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SYNERGY_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("SYNERGY_BINARY", "")
# The data-root order of io/data_root.hpp: SYNERGY_DATA, then SYNERGY_MOCAP_DIR.
MOCAP = Path(os.environ.get("SYNERGY_DATA") or os.environ.get("SYNERGY_MOCAP_DIR") or SOURCE_DIR.parent / "shared" / "mocap")
SYNTHETIC = SOURCE_DIR / "datasets" / "synthetic_reaching" / "reaching.csv"


def pytest_sessionstart(session: pytest.Session) -> None:
    import synergy

    where = Path(synergy.__file__).resolve()
    if os.environ.get("SYNERGY_EXPECT_INSTALLED") == "1" and SOURCE_DIR.resolve() in where.parents:
        raise pytest.UsageError(f"SYNERGY_EXPECT_INSTALLED=1, but synergy was imported from the source tree: {where}")


def require(path: Path) -> Path:
    """`path`, or a skip (a failure under CI) when it is missing."""
    if not path.exists():
        message = f"shared data not found: {path} (set SYNERGY_MOCAP_DIR)"
        if os.environ.get("CI") == "true":
            pytest.fail(message + "; CI needs it")
        pytest.skip(message)
    return path


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the synergy command-line tool of this build."""
    if not BINARY:
        pytest.fail("SYNERGY_BINARY is not set (run the tests through CTest)")
    r = subprocess.run([BINARY, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"synergy {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def cli_json(*args: str) -> dict:
    return json.loads(cli(*args).stdout)


@pytest.fixture
def hugmp() -> Path:
    return require(MOCAP / "hug_mp" / "csv" / "S01_trajs.csv")
