"""The messages between a job's runner (in a worker) and the manager (in the service), and the
worker pool's own, as small frozen dataclasses.

They are the whole contract of the executor seam: a runner only ever *emits* these (picklable:
they cross a ``multiprocessing`` queue or a Dask queue unchanged) and never touches the database;
the manager turns them into rows and events with one ``match``. ``StopReason`` travels the other
way, as the value of a worker's stop flag.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum


class StopReason(IntEnum):
    """Why a runner is asked to stop early (an int: it lives in a shared ``multiprocessing.Value``)."""

    NONE = 0
    CANCEL = 1  # the user cancelled: the job ends ``cancelled``
    SHUTDOWN = 2  # the service stops: the job checkpoints and goes back to the queue


# -- from a runner ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Progress:
    """One finished iteration (``iteration`` is 0-based)."""

    job_id: int
    iteration: int
    best_cost: float
    mean_cost: float
    evaluations: int
    elapsed_s: float

    def row(self) -> dict:
        """The convergence row the store keeps (``repository.record_progress``)."""
        return {"iteration": self.iteration, "best_cost": self.best_cost, "mean_cost": self.mean_cost,
                "evaluations": self.evaluations, "elapsed_s": self.elapsed_s}


@dataclass(frozen=True)
class Checkpoint:
    """The optimizer's ``state_dict()`` as JSON after ``iteration`` completed iterations."""

    job_id: int
    iteration: int
    state_json: str


@dataclass(frozen=True)
class Done:
    """The run finished its budget: the best gains' result, evaluation rows and trajectory blobs
    (``(scenario, wind, Trajectory.to_bytes())``)."""

    job_id: int
    result: dict  # {gains, cost, evaluations, elapsed_s, steps_simulated, stability}; evaluation rows carry exit_reason
    evaluations: list[dict] = field(default_factory=list)
    trajectories: list[tuple[str, bool, bytes]] = field(default_factory=list)


@dataclass(frozen=True)
class Stopped:
    """The run stopped on request (its last checkpoint was sent just before)."""

    job_id: int
    reason: StopReason


@dataclass(frozen=True)
class Failed:
    """The run raised: ``error`` is one line for the job's public record, ``trace`` the traceback
    for the service's log."""

    job_id: int
    error: str
    trace: str = ""


# -- from the local worker pool ---------------------------------------------------------------
@dataclass(frozen=True)
class Ready:
    """Worker ``worker`` (slot index) started as process ``pid``."""

    worker: int
    pid: int


@dataclass(frozen=True)
class Idle:
    """Worker ``worker`` finished ``job_id`` (whatever the outcome) and takes the next task."""

    worker: int
    job_id: int


@dataclass(frozen=True)
class Died:
    """The worker process running ``job_id`` exited without a final message (killed, crashed)."""

    job_id: int
    exit_code: int | None


#: What a runner emits.
RunnerMessage = Progress | Checkpoint | Done | Stopped | Failed
#: What ``Executor.messages`` returns.
Message = Progress | Checkpoint | Done | Stopped | Failed | Ready | Idle | Died
