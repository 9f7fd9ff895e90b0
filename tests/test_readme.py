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
