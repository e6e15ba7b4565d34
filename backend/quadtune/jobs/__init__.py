"""Jobs: configuration, the runner (in workers), executors, and the manager (in the service)."""

from quadtune.jobs.config import normalize_config, tune_kwargs
from quadtune.jobs.executor import Executor, LocalProcessExecutor, Task
from quadtune.jobs.manager import Conflict, JobManager, NotFound

__all__ = ["Conflict", "Executor", "JobManager", "LocalProcessExecutor", "NotFound", "Task", "normalize_config",
           "tune_kwargs"]
