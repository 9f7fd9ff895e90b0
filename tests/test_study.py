"""The one study scaffold on its own (no engine): the folder held once, leftovers removed, other settings refused,
jobs run in fresh processes whose failures leave error files and whose successes can make more jobs."""
import os

import pytest

from multiscale.errors import ParameterError
from multiscale.io import write_json
from multiscale.study import Job, More, Study


def square(x):
    """A worker task: x squared, or a failure for a negative x."""
    if x < 0:
        raise ValueError(f"negative {x}")
    return x * x


def test_the_folder_is_held_once_and_cleaned_when_taken(tmp_path):
    leftover = tmp_path / ".result.json.multiscale-123.tmp"
    tmp_path.mkdir(exist_ok=True)
    leftover.write_text("half a file")
    dead, alive = tmp_path / "runs" / "a.running", tmp_path / "runs" / "b.running"
    dead.parent.mkdir()
    dead.write_text("999999999")
    alive.write_text(str(os.getpid()))
    with Study(tmp_path, "test study") as study:
        assert not leftover.exists()
        with pytest.raises(ParameterError, match="no other process"), Study(tmp_path, "second"):
            pass
        assert study.remove_dead_markers("runs/*.running") == [dead] and alive.exists()
    with Study(tmp_path, "again"):  # released at the end of the block
        pass


def test_other_settings_are_refused_naming_the_keys(tmp_path):
    study = Study(tmp_path, "test study")
    study.refuse_changed({"radius": 3.0, "dt": 0.005}, {"radius": 3.0, "dt": 0.005, "new": 1}, "runs")
    with pytest.raises(ParameterError, match="differ in dt") as err:
        study.refuse_changed({"radius": 3.0, "dt": 0.005}, {"radius": 3.0, "dt": 0.002}, "runs")
    assert err.value.name == "--out"
    with pytest.raises(ParameterError, match="differ in new"):
        study.refuse_changed({"radius": 3.0}, {"radius": 3.0, "new": 1}, "runs", keys=["radius", "new"])


def test_jobs_fail_into_their_error_files_succeed_clearing_them_and_make_more(tmp_path):
    stale = tmp_path / "b.error.json"
    write_json(stale, {"error": "from an earlier try"})
    jobs = [Job("a", square, (-1,), fails=((tmp_path / "a.error.json", {"run": "a"}),)),
            Job("b", square, (3,), clears=(stale,))]

    def then(job, value):
        return More([Job("c", square, (value,))]) if job.key == "b" else value

    with Study(tmp_path, "test study") as study:
        run = study.execute(jobs, then=then, workers=2, retries=1, progress=False)
    assert [(job.key, value) for job, value in run.done] == [("c", 81)]
    assert run.failed == [{"run": "a", "error": run.failed[0]["error"], "attempts": 2}]
    assert "negative -1" in run.failed[0]["error"] and run.retried == 1
    assert (tmp_path / "a.error.json").is_file() and not stale.exists()


_CONTENDER = """
import sys, time
from multiscale.errors import ParameterError
from multiscale.lock import FolderLock
start = float(sys.argv[2])
while time.time() < start:
    pass
try:
    lock = FolderLock(sys.argv[1], "contender").acquire()
except ParameterError:
    print("refused")
else:
    print("owner")
    time.sleep(1.5)
    lock.release()
"""


@pytest.mark.slow  # 5 x 8 processes, the owner holding 1.5 s each time, ~13 s: CI's second step
def test_one_owner_even_when_many_try_in_the_same_instant(tmp_path):
    """Eight processes released at the same instant on a fresh folder, five times: exactly one owns it each time
    (a lock file created but not yet written is no stale lock; a stale one is taken over by one only)."""
    import subprocess
    import sys
    import time
    for trial in range(5):
        folder = tmp_path / f"t{trial}"
        start = time.time() + 1.0
        procs = [subprocess.Popen([sys.executable, "-c", _CONTENDER, str(folder), repr(start)], stdout=subprocess.PIPE,
                                  text=True) for _ in range(8)]
        said = [p.communicate(timeout=60)[0].strip() for p in procs]
        assert said.count("owner") == 1, (trial, said)


def test_a_worker_that_runs_other_sources_is_not_believed(tmp_path):
    """The package edited while a study runs: a worker imports what is on disk, the parent runs what it imported;
    the worker's result is then refused, not recorded under the parent's code."""
    with Study(tmp_path, "test study") as study:
        ok = study.execute([Job("same", square, (2,))], workers=1, progress=False)
        study.code = "0" * 64  # as if this process had imported other sources than its workers find on disk
        other = study.execute([Job("edited", square, (3,), fails=((tmp_path / "edited.error.json", {}),))],
                              workers=1, progress=False)
    assert [v for _, v in ok.done] == [4] and not other.done
    assert "other package sources" in other.failed[0]["error"] and (tmp_path / "edited.error.json").is_file()
