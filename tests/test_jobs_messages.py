"""The runner ⇄ executor ⇄ manager contract: typed, picklable messages and one status vocabulary."""

from __future__ import annotations

import pickle

from quadtune.jobs.messages import Checkpoint, Died, Done, Failed, Idle, Progress, Ready, Stopped, StopReason
from quadtune.jobs.runner import run_job
from quadtune.store.status import ACTIVE, FINISHED, RETRYABLE, JobStatus


def test_messages_cross_a_process_boundary_unchanged():
    msgs = [Progress(1, 0, 2.0, 3.0, 8, 0.1), Checkpoint(1, 1, "{}"), Done(1, {"cost": 1.0}, [{"a": 1}],
            [("step", False, b"x")]), Stopped(1, StopReason.SHUTDOWN), Failed(1, "boom"), Ready(0, 123),
            Idle(0, 1), Died(1, -9)]
    for msg in msgs:
        assert pickle.loads(pickle.dumps(msg)) == msg
    assert Progress(1, 4, 2.0, 3.0, 8, 0.1).row() == {"iteration": 4, "best_cost": 2.0, "mean_cost": 3.0,
                                                       "evaluations": 8, "elapsed_s": 0.1}


def test_statuses_partition():
    assert FINISHED | ACTIVE == set(JobStatus) and not FINISHED & ACTIVE
    assert RETRYABLE < FINISHED and JobStatus.SUCCEEDED not in RETRYABLE
    assert JobStatus("running") == "running"  # stored and served as its plain value


def test_runner_emits_progress_then_a_stop():
    """A cancel request after the first iteration: progress rows, the last checkpoint, then Stopped."""
    from quadtune.jobs import normalize_config

    cfg = normalize_config("random", ["step"], 4, 5, 0, duration=0.5)
    out: list = []
    run_job(7, cfg, None, out.append, lambda: StopReason.CANCEL if out else StopReason.NONE)
    assert [type(m) for m in out] == [Progress, Checkpoint, Stopped]
    assert out[0].job_id == 7 and out[1].iteration == 1 and out[2].reason == StopReason.CANCEL
