"""The Python examples (crates/argos-py/examples) run, each in a subprocess with short durations:
their plots are real images and their printed results say what the examples claim."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import argos

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REPO_ROOT = EXAMPLES.parent.parent.parent


def run_example(name, *args, timeout=120):
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *map(str, args)],
        capture_output=True, text=True, timeout=timeout, cwd=REPO_ROOT,
    )
    assert out.returncode == 0, f"{name} failed:\n{out.stdout}\n{out.stderr}"
    return out.stdout


def check_png(path, size):
    """A PNG of ``size`` (width, height) px that matplotlib reads back, with a drawing on it."""
    image = pytest.importorskip("matplotlib.image")
    assert path.is_file() and path.stat().st_size > 10_000
    img = image.imread(path)
    assert img.shape[:2] == (size[1], size[0]), img.shape
    rgb = (img[..., :3] * 255).round().astype(np.uint8).reshape(-1, 3)
    assert len(np.unique(rgb, axis=0)) > 20  # lines, text, antialiasing: not blank
    assert 0.02 < np.mean(np.any(rgb < 200, axis=1)) < 0.6  # some ink, mostly background


def test_velocity_sweep(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "sweep.png"
    out = run_example("velocity_sweep.py", png, "--duration", 3, "--speeds", 0.2, 0.5)
    check_png(png, (1100, 450))
    rows = re.findall(r"^\s+(\d\.\d\d)\s+(-?\d\.\d+)\s+[+-]\d\.\d+\s+[+-]\d\.\d+\s+(True|False)", out, re.M)
    assert [r[0] for r in rows] == ["0.20", "0.50"], out
    for cmd, achieved, fell in rows:
        # Framework 2 tracks its command (within 0.06 m/s already in a 3 s run) and stands.
        assert abs(float(achieved) - float(cmd)) < 0.06 and fell == "False", out


def test_optimize_plan(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "plan.png"
    out = run_example("optimize_plan.py", png, "--vx", 0.4, "--steps", 2)
    check_png(png, (900, 800))
    assert re.search(r"trot at 0\.4 m/s: optimal after \d+ iterations", out), out
    mean = float(re.search(r"planned mean v_x (\d\.\d+) m/s", out).group(1))
    assert 0.3 < mean < 0.45
    # The planned forces hold the robot up on average (vertical momentum balance).
    total, weight = map(float, re.search(r"total normal force mean ([\d.]+) N \(weight ([\d.]+) N\)", out).groups())
    assert abs(total / weight - 1) < 0.05, out


def test_custom_controller(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "custom.png"
    out = run_example("custom_controller.py", png, "--duration", 1.5)
    check_png(png, (900, 600))
    rms = dict(
        (name, float(v))
        for name, v in re.findall(r"^\s*(pd|pd\+gravity): .*RMS ([\d.]+) cm", out, re.M)
    )
    assert set(rms) == {"pd", "pd+gravity"}, out
    # Gravity compensation removes most of the PD's static sag; what stays is the ground's
    # compression (~1.3 cm) plus the squat's dynamic lag.
    assert rms["pd+gravity"] < 0.5 * rms["pd"], out
    assert rms["pd+gravity"] < 2.0


def test_gym_random(tmp_path):
    pytest.importorskip("gymnasium")
    pytest.importorskip("matplotlib")
    png = tmp_path / "gym.png"
    out = run_example("gym_random.py", png, "--steps", 150, "--seed", 1)
    check_png(png, (900, 800))
    assert "observation space (48,)" in out
    random_part, zero_part = out.split("zero policy:")
    assert "random policy: 150 steps" in random_part
    # The zero action holds the stance: one episode, uncut by a fall.
    assert re.search(r"episode 0: command [\d.]+ m/s, 150 steps, return [\d.]+, ended: cut", zero_part), out
    assert "ended: fell" not in zero_part


def test_kinematics_tour_prints_the_crate_version():
    # argos.__version__ is the Rust workspace's version (the package metadata's, test_package).
    cargo = (REPO_ROOT / "Cargo.toml").read_text()
    section = cargo.split("[workspace.package]", 1)[1].split("\n[", 1)[0]
    version = re.search(r'^version\s*=\s*"([^"]+)"', section, re.M).group(1)
    assert argos.__version__ == version
    assert re.fullmatch(r"\d+\.\d+\.\d+", version)
    out = run_example("kinematics_tour.py")
    assert f"argos {version}" in out


@pytest.mark.parametrize(
    "name, args, expect",
    [
        ("stand.py", [200], r"200 steps of 1 ms: t = 0\.200 s"),
        ("walk.py", [1.0, "{tmp}/walk.mcap"], r"recorded \d+ samples to"),
        ("force_distribution_walk.py", [1.0], r"QP: \d+ solves"),
    ],
)
def test_existing_examples_still_run(tmp_path, name, args, expect):
    out = run_example(name, *[str(a).format(tmp=tmp_path) for a in args])
    assert re.search(expect, out), out
