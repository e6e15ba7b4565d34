"""Jobs: configuration, the runner (in workers), executors, and the manager (in the service)."""

from quadtune.jobs.config import normalize_config, tune_kwargs
from quadtune.jobs.executor import Executor, LocalProcessExecutor, Task, make_executor
from quadtune.jobs.manager import JobManager

__all__ = ["Executor", "JobManager", "LocalProcessExecutor", "Task", "make_executor", "normalize_config", "tune_kwargs"]
