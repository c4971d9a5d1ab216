"""Runs recorded to MCAP: read back with argos.read_run, and every channel decodes against its
JSON Schema when opened with the independent `mcap` package."""

import json

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

import argos

TOPICS = {"/tf", "/robot", "/contact_forces", "/robot_description", "/joints", "/base", "/feet", "/imu"}


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("runs") / "stand.mcap"
    sim = argos.Sim()
    q = argos.thesis_stance()
    sim.start_recording(path, rate_hz=100.0, controller="pytest stand")
    last = None
    for _ in range(300):
        last = sim.step(q, kp=1e6, kd=1e4)
    sim.stop_recording()
    return path, last


def test_read_run_returns_arrays(run_file):
    path, last = run_file
    run = argos.read_run(path)
    n = len(run["t"])
    assert n == 30
    assert run["q"].shape == (n, 12) and run["tau"].shape == (n, 12)
    assert run["foot_forces"].shape == (n, 4, 3) and run["contact"].dtype == np.bool_
    np.testing.assert_allclose(run["q_des"][-1], argos.thesis_stance())
    np.testing.assert_allclose(run["kp"], 1e6)
    np.testing.assert_allclose(np.diff(run["t"]), 0.01, atol=1e-12)
    # The feet carry the weight once settled.
    assert run["foot_forces"][-1][:, 2].sum() == pytest.approx(52.96 * 9.81, rel=0.01)
    assert run["summary"]["stop"]["kind"] == "completed"
    assert "control_period" in run["config_toml"]
    assert run["t"][-1] <= last["t"]


def test_every_channel_decodes_against_its_schema(run_file):
    path, _ = run_file
    seen = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        validators = {}
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            if schema.id not in validators:
                spec = json.loads(schema.data)
                jsonschema.Draft7Validator.check_schema(spec)
                validators[schema.id] = jsonschema.Draft7Validator(spec)
            validators[schema.id].validate(json.loads(message.data))
            seen[channel.topic] = schema.name
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = [a.name for a in reader.iter_attachments()]
    assert set(seen) == TOPICS
    assert seen["/tf"] == "foxglove.FrameTransforms"
    assert seen["/robot"] == seen["/contact_forces"] == "foxglove.SceneUpdate"
    assert metadata["argos.config"]["controller"] == "pytest stand"
    assert json.loads(metadata["argos.summary"]["summary_json"])["stop"]["kind"] == "completed"
    assert attachments == ["argos.urdf"]


def test_recording_errors(tmp_path):
    sim = argos.Sim()
    with pytest.raises(argos.RecordError):
        sim.start_recording(tmp_path / "no" / "such" / "dir" / "x.mcap")
    with pytest.raises(argos.InvalidInputError):
        sim.start_recording(tmp_path / "x.mcap", rate_hz=float("nan"))
    sim.start_recording(tmp_path / "y.mcap")
    with pytest.raises(argos.RecordError):
        sim.start_recording(tmp_path / "z.mcap")
    sim.stop_recording()
    with pytest.raises(argos.RecordError):
        argos.read_run(tmp_path / "missing.mcap")
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(argos.RecordError):
        argos.read_run(tmp_path / "junk.mcap")
