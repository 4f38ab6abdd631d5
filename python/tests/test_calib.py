"""Calibration from Python: the tool's rig from the same recordings, near the simulator's true rig."""

import numpy as np
import pytest

import ergbd
from conftest import tool


@pytest.fixture(scope="module")
def calibration_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    tool("simulate", "--scene", "calibration", "--poses", 6, "--duration", 0.02, "--out", out)
    return out


def test_calibrate_gives_the_tools_rig_near_the_truth(calibration_set, tmp_path):
    views = sorted(calibration_set.glob("view_*.raw"))
    c = ergbd.calibrate(views)
    assert len(c.views) == 6 and sum(v["used"] for v in c.views) >= 4
    assert c.camera_rms < 0.5 and c.stereo_rms < 1.0
    tool("calibrate", calibration_set, "--out", tmp_path / "tool.yaml")
    theirs = ergbd.load_rig(tmp_path / "tool.yaml")
    np.testing.assert_allclose(c.rig.camera.K, theirs.camera.K, rtol=1e-6)
    np.testing.assert_allclose(c.rig.T, theirs.T, rtol=1e-6, atol=1e-6)
    truth = ergbd.load_rig(calibration_set / "rig.yaml")
    assert abs(c.rig.camera.fx / truth.camera.fx - 1) < 0.01
    assert abs(c.rig.baseline_mm / truth.baseline_mm - 1) < 0.02
    c.save(tmp_path / "mine.yaml")
    np.testing.assert_allclose(ergbd.load_rig(tmp_path / "mine.yaml").R, c.rig.R, atol=1e-9)


def test_too_few_views_raise_calibration_error(calibration_set):
    with pytest.raises(ergbd.CalibrationError, match="view"):
        ergbd.calibrate(sorted(calibration_set.glob("view_*.raw"))[:2])


def test_calibrate_colour_gives_the_tools_response(tmp_path):
    chart = tmp_path / "chart"
    tool("simulate", "--scene", "colorchecker", "--duration", 0.06, "--out", chart)
    rig, samples, scans = ergbd.calibrate_colour(chart / "recording.raw", ergbd.load_rig(chart / "rig.yaml"))
    assert samples > 1000 and scans >= 3
    rig.save(tmp_path / "mine.yaml")
    tool("calibrate-color", chart / "recording.raw", "--rig", chart / "rig.yaml", "--out", tmp_path / "tool.yaml")
    mine, theirs = colour_keys(tmp_path / "mine.yaml"), colour_keys(tmp_path / "tool.yaml")
    assert "colour_gain_rgb" in theirs and mine == theirs


def colour_keys(path):
    """The rig file's colour_* entries, each key with its lines (OpenCV's YAML: continuation lines are indented)."""
    entries, key = {}, None
    for line in path.read_text().splitlines():
        if line and not line[0].isspace():
            key = line.split(":")[0] if line.startswith("colour_") else None
        if key:
            entries.setdefault(key, []).append(line)
    return entries
