"""The documented tour (docs/tutorial.md) runs as written: every ``sh`` block's commands and every
``python`` block, in order, in a scratch directory inside the repository (so that ``cargo run``
finds the workspace), and the files the tutorial promises exist. A step that fails names the
command and shows its output."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
TUTORIAL = ROOT / "docs" / "tutorial.md"


def blocks():
    """(language, text) of each fenced block of the tutorial, in order."""
    text = TUTORIAL.read_text()
    return [(m.group(1), m.group(2)) for m in re.finditer(r"```(\w+)\n(.*?)```", text, re.S)]


def test_tutorial_has_the_whole_tour():
    langs = [lang for lang, _ in blocks()]
    assert langs.count("sh") >= 4 and langs.count("python") >= 2, langs
    joined = "\n".join(body for lang, body in blocks() if lang == "sh")
    for step in ["walk", "report", "optimize", "--track"]:
        assert step in joined, step


@pytest.mark.skipif(shutil.which("cargo") is None, reason="needs cargo")
def test_the_tour_runs_as_written():
    work = ROOT / "target" / "tour-test"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    env = dict(os.environ)
    # The tutorial's `python` is the one with argos installed (its virtualenv).
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("MPLBACKEND", "Agg")
    for lang, body in blocks():
        if lang == "sh":
            for line in body.splitlines():
                cmd = line.split("#", 1)[0].strip()
                if not cmd:
                    continue
                r = subprocess.run(
                    cmd, shell=True, cwd=work, env=env, capture_output=True, text=True, timeout=1200
                )
                assert r.returncode == 0, f"`{cmd}` failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
        elif lang == "python":
            r = subprocess.run(
                [sys.executable, "-c", body],
                cwd=work,
                env=env,
                capture_output=True,
                text=True,
                timeout=600,
            )
            assert r.returncode == 0, f"python block failed:\n{body}\n{r.stdout}\n{r.stderr}"
    for f in [
        "walk.mcap",
        "report/index.html",
        "report/top_view.png",
        "toe_report/foot_forces.png",
        "plan.json",
        "plan_report/com_position.png",
        "track.mcap",
        "track_report/tracking_error.png",
        "py_report/index.md",
    ]:
        assert (work / f).is_file(), f"the tour did not write {f}"
    shutil.rmtree(work, ignore_errors=True)
