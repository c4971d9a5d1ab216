"""argos.report: the thesis's figures of a recorded run from Python, and its errors."""

import numpy as np
import pytest

import argos

matplotlib_image = pytest.importorskip("matplotlib.image")


def _png_stats(path):
    """(width, height, distinct colours, share of non-white pixels) of a PNG."""
    img = matplotlib_image.imread(str(path))[..., :3]
    h, w, _ = img.shape
    colours = np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    ink = float(np.mean(np.any(img < 0.999, axis=2)))
    return w, h, len(colours), ink


def test_report_of_a_framework_2_walk(tmp_path):
    mcap = tmp_path / "walk.mcap"
    run = argos.walk(controller="vmc", vx=0.4, duration=2.0, record=str(mcap))
    assert not run["summary"]["fell"]
    rep = argos.report(mcap, tmp_path / "report", title="two seconds of trot")
    files = [f["file"] for f in rep["figures"]]
    assert files == [
        "com_position.png",
        "com_velocity.png",
        "orientation.png",
        "joint_angles.png",
        "joint_velocities.png",
        "joint_torques.png",
        "foot_trajectories.png",
        "foot_forces.png",
        "body_wrench.png",
        "top_view.png",
    ]
    assert [s[0] for s in rep["skipped"]] == ["estimate.png", "tracking_error.png"]
    assert rep["title"] == "two seconds of trot"
    for f in files:
        w, h, colours, ink = _png_stats(tmp_path / "report" / f)
        assert w >= 600 and h >= 200
        assert colours > 20 and ink > 0.03, f"{f}: {colours} colours, {ink:.1%} ink (blank?)"
    index = open(rep["index_md"]).read()
    assert "# two seconds of trot" in index and "steady_mean_base_velocity" in index


def test_report_errors(tmp_path):
    with pytest.raises(argos.RecordError, match="cannot read the run"):
        argos.report(tmp_path / "missing.mcap", tmp_path / "r")
    bad = tmp_path / "bad.mcap"
    bad.write_text("not an mcap")
    with pytest.raises(argos.RecordError):
        argos.report(bad, tmp_path / "r")
