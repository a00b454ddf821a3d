"""The sweep executor (ttbot.executor): a Dask cluster gives the same numbers as the local
process pool, in job order; Ctrl-C ends a sweep at once with exit status 130, its workers gone,
no traceback and no result file."""

import os
import signal
import subprocess
import sys
import time

from ttbot import evaluate, rallies
from ttbot.executor import LocalExecutor, make_executor

# Two cases far apart (the forehand pose returns forehand serves, the middle pose misses the
# backhand ones), so results handed back in the wrong order would show.
CASES = [("forehand", "forehand", 0.1), ("backhand", "middle", 0.1)]


def test_dask_cluster_gives_the_same_evaluation_as_the_process_pool(dask_scheduler):
    t0 = time.monotonic()
    pool = evaluate.evaluate_many(CASES, serves=4, seed=3, workers=2)
    t1 = time.monotonic()
    dask = evaluate.evaluate_many(CASES, serves=4, seed=3, scheduler=dask_scheduler)
    t2 = time.monotonic()
    print(f"\n[executor] pool {t1 - t0:.1f} s, dask {t2 - t1:.1f} s:\n  "
          + "\n  ".join(evaluate.format_result(r) for r in dask))
    assert dask == pool
    assert pool[0].serves == pool[1].serves == 4
    assert pool[0].success_rate > pool[1].success_rate  # the order is the cases' order


def test_dask_cluster_gives_the_same_rally_figures_as_the_process_pool(dask_scheduler):
    pool = rallies.survey(("A", "C"), duration=8.0, seed=2, workers=2)
    dask = rallies.survey(("A", "C"), duration=8.0, seed=2, scheduler=dask_scheduler)
    assert dask == pool
    assert pool["A"]["opponent_swings"] > 0


def _square(x):
    return x * x


def test_map_keeps_the_job_order_and_raises_the_first_failure():
    jobs = list(range(7))
    with make_executor(workers=2) as ex:
        assert ex.map(_square, jobs, desc="squares") == [j * j for j in jobs]
    with LocalExecutor(workers=1) as ex:  # in-process
        assert ex.map(_square, jobs) == [j * j for j in jobs]
    try:
        with make_executor(workers=2) as ex:
            ex.map(_square, [1, "x", 3])
    except TypeError as e:
        assert "can't multiply" in str(e)
    else:
        raise AssertionError("a failing job must fail the sweep")


def test_ctrl_c_ends_a_sweep_with_130_and_leaves_no_result(tmp_path):
    out = tmp_path / "eval.json"
    # Its own session, so that SIGINT goes to its whole process group, as a terminal's Ctrl-C does.
    proc = subprocess.Popen([sys.executable, "-m", "ttbot", "eval", "launcher", "--serves", "200", "--workers", "2",
                             "--json", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    time.sleep(3.0)  # imports, the pool started, the first runs under way (the sweep takes ~30 s)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=30)
    took = time.monotonic() - sent
    print(f"\n[executor] exit {proc.returncode} {took:.2f} s after SIGINT; stderr {stderr!r}")
    assert proc.returncode == 130
    assert "Traceback" not in stderr and "interrupted" in stderr
    assert stdout == "" and not out.exists() and not list(tmp_path.iterdir())
    assert took < 3.0, "the runs under way must not be waited for"
    time.sleep(0.2)
    try:
        os.killpg(proc.pid, 0)
        left = subprocess.run(["ps", "-o", "pid,cmd", "-g", str(proc.pid)], capture_output=True, text=True).stdout
        raise AssertionError(f"processes left in the sweep's group:\n{left}")
    except ProcessLookupError:
        pass
