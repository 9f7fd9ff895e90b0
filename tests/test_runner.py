"""The one runner for fresh-process work: results by key, retries, a dead worker, a fresh process per task."""
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from multiscale.errors import ParameterError
from multiscale.runner import Runner


def square(x):
    return x * x


def pid_of(_):
    return os.getpid()


def fail_until(flag_dir: str, key: str, failures: int):
    """Raise on the first ``failures`` calls for ``key`` (counted in files), then return ``key``."""
    calls = len(list(Path(flag_dir).glob(f"{key}.*")))
    (Path(flag_dir) / f"{key}.{calls}").touch()
    if calls < failures:
        raise ValueError(f"attempt {calls + 1} of {key} fails")
    return key


def die_once(flag: str, value):
    """SIGKILL this worker process the first time (as the out-of-memory killer would), return ``value`` after."""
    if not Path(flag).exists():
        Path(flag).touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return value


def test_results_come_back_by_key_each_in_a_fresh_process():
    with Runner(2, progress=False) as runner:
        for i in range(5):
            runner.submit(i, square, i)
        for i in range(3):
            runner.submit(("pid", i), pid_of, i)
        outcomes = {o.key: o for o in runner}
    assert {k: o.value for k, o in outcomes.items() if isinstance(k, int)} == {i: i * i for i in range(5)}
    assert all(o.ok and o.attempts == 1 for o in outcomes.values())
    pids = {outcomes[("pid", i)].value for i in range(3)}
    assert len(pids) == 3 and os.getpid() not in pids  # max_tasks_per_child=1: no process runs two tasks


def test_tasks_submitted_while_iterating_run_too():
    with Runner(1, progress=False) as runner:
        runner.submit("first", square, 3)
        seen = []
        for o in runner:
            seen.append((o.key, o.value))
            if o.key == "first":
                runner.submit("second", square, o.value)
    assert seen == [("first", 9), ("second", 81)]


@pytest.mark.parametrize("retries,failures,ok,attempts", [(0, 1, False, 1), (1, 1, True, 2), (1, 2, False, 2),
                                                          (2, 2, True, 3)])
def test_retry_policy(tmp_path, retries, failures, ok, attempts):
    with Runner(1, retries=retries, progress=False) as runner:
        runner.submit("k", fail_until, str(tmp_path), "k", failures)
        (outcome,) = list(runner)
        assert runner.retried == attempts - 1
    assert outcome.ok is ok and outcome.attempts == attempts
    if not ok:
        assert outcome.error == f"ValueError: attempt {attempts} of k fails"


def test_a_dead_worker_counts_one_attempt_and_the_other_tasks_finish(tmp_path):
    flag = tmp_path / "died"
    with Runner(1, retries=1, progress=False) as runner:
        runner.submit("victim", die_once, str(flag), "back")
        for i in range(3):
            runner.submit(i, square, i)
        outcomes = {o.key: o for o in runner}
    assert flag.exists() and outcomes["victim"].ok and outcomes["victim"].value == "back"
    assert outcomes["victim"].attempts == 2
    assert {i: outcomes[i].value for i in range(3)} == {0: 0, 1: 1, 2: 4}
    assert all(outcomes[i].attempts == 1 for i in range(3))  # not started when the pool broke: resubmitted as is


def test_a_dead_worker_without_retries_is_a_failure_naming_it(tmp_path):
    with Runner(1, retries=0, progress=False) as runner:
        runner.submit("victim", die_once, str(tmp_path / "died"), "back")
        (outcome,) = list(runner)
    assert not outcome.ok and "worker process died" in outcome.error


def test_bad_settings_refused():
    with pytest.raises(ParameterError, match="workers"):
        Runner(0, progress=False)
    with pytest.raises(ParameterError, match="retries"):
        Runner(1, retries=-1, progress=False)


def slow(seconds, value):
    import time
    time.sleep(seconds)
    return value


def die_after(seconds):
    import time
    time.sleep(seconds)
    os.kill(os.getpid(), signal.SIGKILL)


def test_only_the_run_in_the_dead_worker_pays_for_it():
    """Two workers: one is SIGKILLed mid-run while the other is busy. The pool ends the busy one too (SIGTERM); it
    unwinds, so its run is resubmitted without an attempt, and with no retries at all it still succeeds."""
    with Runner(2, retries=0, progress=False) as runner:
        runner.submit("busy", slow, 3.0, "done")
        runner.submit("victim", die_after, 0.5)
        outcomes = {o.key: o for o in runner}
    assert not outcomes["victim"].ok and "worker process died" in outcomes["victim"].error
    assert outcomes["busy"].ok and outcomes["busy"].value == "done" and outcomes["busy"].attempts == 1


class _DiesWhenUnpickled:
    """An argument whose unpickling ends the worker process (os._exit) before the task starts: no marker is ever
    written, as when a module breaks between the parent's start and a worker's import."""

    def __reduce__(self):
        return os._exit, (3,)


def test_workers_that_die_before_their_marker_still_count_attempts():
    """Every worker for this task dies while starting: the runner runs one task at a time from then on, charges
    the one whose worker died and does not resubmit it for ever (nor charge the task beside it)."""
    with Runner(1, retries=2, progress=False) as runner:
        runner.submit("doomed", square, _DiesWhenUnpickled())
        runner.submit("fine", square, 3)
        outcomes = {o.key: o for o in runner}
    assert not outcomes["doomed"].ok and outcomes["doomed"].attempts == 3
    assert "worker process died" in outcomes["doomed"].error
    assert outcomes["fine"].ok and outcomes["fine"].value == 9 and outcomes["fine"].attempts == 1  # not charged


ORPHAN_SCRIPT = """
import os, sys, time
from pathlib import Path
from multiscale.runner import Runner

def sleeper(path):
    Path(path).write_text(str(os.getpid()))
    time.sleep(120)

if __name__ == "__main__":
    with Runner(1, retries=0, progress=False) as runner:
        runner.submit("long", sleeper, sys.argv[1])
        list(runner)
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_a_worker_whose_parent_is_killed_ends_itself(tmp_path):
    """SIGKILL of the parent (it cannot stop its workers then): the worker used to run its task to the end for
    nobody; it now ends within a few seconds (ORPHAN_CHECK_SECONDS)."""
    import subprocess
    import sys
    import time
    script, flag = tmp_path / "orphan.py", tmp_path / "worker.pid"
    script.write_text(ORPHAN_SCRIPT)
    parent = subprocess.Popen([sys.executable, str(script), str(flag)], cwd=tmp_path)
    deadline = time.monotonic() + 60
    while not flag.exists() or not flag.read_text():
        assert time.monotonic() < deadline and parent.poll() is None, "the worker never started"
        time.sleep(0.1)
    worker = int(flag.read_text())
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 10
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(worker), "the orphaned worker is still running"


UNGUARDED = """import os
from multiscale.runner import Runner

with Runner(1, progress=False) as r:
    r.submit(1, os.getpid)
"""
GUARDED = """import os
from multiscale.runner import Runner


def main():
    with Runner(1, progress=False) as r:
        r.submit(1, os.getpid)
        print([o.ok for o in r])


if __name__ == "__main__":
    main()
"""
GUARDED_AND = """import os
import sys
from multiscale.runner import Runner

if __name__ == "__main__" and len(sys.argv) > 0:
    with Runner(1, progress=False) as r:
        r.submit(1, os.getpid)
        print([o.ok for o in r])
"""
OTHER_IF = """import os
from multiscale.runner import Runner

if __name__ != "x":
    Runner(1, progress=False)
"""


@pytest.mark.parametrize("script,line", [(UNGUARDED, 4), (OTHER_IF, 5), (GUARDED, None), (GUARDED_AND, None)])
def test_a_script_without_the_main_guard_is_refused_before_a_worker_starts(tmp_path, script, line):
    """Spawned workers import the main script again: unguarded, every worker died starting the study anew (a
    traceback each, the run "died" with no reason given); the parent refuses it now, naming the line."""
    path = tmp_path / "study.py"
    path.write_text(script)
    done = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    if line is None:
        assert done.returncode == 0, done.stderr
        assert done.stdout.strip() == "[True]"
    else:
        assert done.returncode == 1
        assert f"study.py, line {line}:" in done.stderr and "if __name__ == \"__main__\":" in done.stderr
        assert "spawn_main" not in done.stderr  # no worker was started
