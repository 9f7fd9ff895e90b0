"""The README's Python quick start runs as written (a fresh process in an empty folder) and leaves what it says."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow  # a sweep, a fit with its calibration and a 60-sphere throw, ~50 s: CI's second step
def test_the_quick_start_runs_as_written(tmp_path):
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    script = tmp_path / "quick_start.py"
    script.write_text(code)
    res = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    assert (tmp_path / "results" / "handoff.json").is_file() and (tmp_path / "impact.png").stat().st_size > 10_000
    assert (tmp_path / "run" / "trajectory.lammpstrj").is_file()


@pytest.mark.slow  # the main job on its default scene, ~2-3 min: CI's second step
def test_the_main_job_runs_as_written(tmp_path):
    """The README's first command, after its install, in an empty folder: the whole default pipeline (it broke once
    after its sweep, at the bridge's check of the top speed, and no test ran it)."""
    line = next(ln.strip() for ln in README.read_text().splitlines() if ln.strip().startswith("python3 -m venv")
                and "multiscale pipeline" in ln)
    job = line.rsplit("&&", 1)[1].split()
    assert job[0] == ".venv/bin/multiscale", line
    res = subprocess.run([sys.executable, "-m", "multiscale", *job[1:]], cwd=tmp_path, capture_output=True,
                         text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-2000:]
    report = (tmp_path / "results" / "pipeline" / "report.md").read_text()
    assert "Hertz overlap / R" in report and "| 3.3 |" in report  # the top atomistic speed checked on the DEM law
    assert (tmp_path / "results" / "pipeline" / "handoff.json").is_file()
