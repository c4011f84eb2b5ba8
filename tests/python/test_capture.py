"""Captures from Python: loading, zero-copy read-only views, motions from arrays, the distance."""
import numpy as np
import pytest

import synergy
from conftest import SYNTHETIC


def test_load_selects_like_a_study_source():
    all_p01 = synergy.load(str(SYNTHETIC), subjects=["P01"])
    corner = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["1"])
    assert len(all_p01) > len(corner) == 1
    m = corner[0]
    assert m.frames > 10 and m.points == 5
    assert m.roles[-1] == "end_effector"
    assert m.tags["subject"] == "P01"


def test_formats_lists_the_registered_capture_formats():
    formats = synergy.formats()
    assert {"amc", "bvh", "csv", "hugmp", "synthetic"} <= set(formats)
    assert all(isinstance(s, str) and s for s in formats.values())
    assert "HuG-MP" in formats["hugmp"]


def test_load_passes_the_formats_options(hugmp):
    def upper_arm(m):
        return np.linalg.norm(m.positions[0, 1] - m.positions[0, 0])  # shoulder to elbow

    assert upper_arm(synergy.load(str(hugmp), limit=1)[0]) == pytest.approx(0.30)
    assert upper_arm(synergy.load(str(hugmp), limit=1, options={"upper_arm": 0.4})[0]) == pytest.approx(0.40)
    with pytest.raises(synergy.InputError, match="bogus: unknown option"):
        synergy.load(str(hugmp), options={"bogus": 1})


def test_positions_are_read_only_views_of_the_motion():
    m = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["1"])[0]
    a, b = m.positions, m.positions
    assert a.shape == (m.frames, m.points, 3)
    assert np.shares_memory(a, b), "two reads must view the same C++ storage, not copies"
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1.0
    # The view keeps the motion alive after the Python object is gone.
    del m
    assert np.isfinite(a).all()


def test_angles_view_of_hugmp(hugmp):
    m = synergy.load(str(hugmp), subjects=["S01"], tasks=[1], repetitions=[1], kinds=["reach"])[0]
    q = m.angles
    assert q is not None and q.shape == (m.frames, 4)
    assert np.shares_memory(q, m.angles) and not q.flags.writeable
    assert m.dof_names[0].startswith("q1")


def test_motion_from_arrays_and_distance():
    m = synergy.load(str(SYNTHETIC), subjects=["P01"], targets=["1"])[0]
    copy = synergy.Motion(np.array(m.positions), m.roles, rate_hz=m.rate_hz, name="copy")
    assert synergy.distance(m, copy) == 0.0
    shifted = synergy.Motion(np.array(m.positions) + [0.0, 0.0, 0.01], m.roles, rate_hz=m.rate_hz)
    assert synergy.distance(m, shifted) == pytest.approx(0.01, abs=1e-12)
    assert synergy.frame_distances(m, shifted).shape == (m.frames,)


def test_bad_input_is_an_input_error_naming_the_problem(tmp_path):
    with pytest.raises(synergy.InputError, match="missing.csv"):
        synergy.load(str(tmp_path / "missing.csv"))
    with pytest.raises(ValueError, match="roles"):  # InputError is also a ValueError
        synergy.Motion(np.zeros((3, 2, 3)), ["shoulder", "knee"])
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    with pytest.raises(synergy.InputError, match="bad.bvh"):
        synergy.load(str(bad))


def test_synthesize_reaches_the_target():
    chain = synergy.arm_chain()
    assert chain.dofs == 7 and len(chain.dof_names) == 7
    theta0 = np.radians([0, 0, 10, 10, 0, 80, 0])
    target = np.array([0.45, -0.15, 0.05])
    m = synergy.synthesize(chain, theta0, target, model="SC", ik="SVD")
    assert np.linalg.norm(m.positions[-1, -1] - target) <= 0.005 + 1e-9
    assert np.allclose(chain.end_effector(theta0), m.positions[0, -1])
    fixed = synergy.synthesize(chain, theta0, target, frames=50)
    assert fixed.frames == 50
