"""Where the report's tasks run: in this process, in worker processes, or on a Dask cluster.

:func:`executor` returns an object with ``submit(fn, *args) -> future``
(``future.result()`` returns the value or raises the task's exception) and
``close()``:

* ``jobs=1`` and no scheduler: :class:`SerialExecutor`, every task run at
  submission in this process (the reference the parallel runs must equal);
* ``jobs=N > 1``: :class:`concurrent.futures.ProcessPoolExecutor` with N
  worker processes (``spawn`` start method: exudyn and BLAS are not
  fork-safe);
* ``scheduler="tcp://host:8786"``: a ``dask.distributed`` client of that
  cluster (optional extra ``spinstab[dist]``); the workers need spinstab
  installed.

Tasks are module-level functions with picklable arguments, so the same task
gives the same result wherever it runs.
"""

from __future__ import annotations

import os

from ..errors import ConfigError


def default_jobs() -> int:
    """The machine's cores available to this process (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on Linux
        return max(1, os.cpu_count() or 1)


class _Done:
    """A finished task (value or exception) with the Future interface the report uses
    (``done()``, ``result()``)."""

    def __init__(self, fn, args):
        try:
            self._value, self._error = fn(*args), None
        except Exception as err:  # re-raised by result(), as a pool's future would
            self._value, self._error = None, err

    def done(self) -> bool:
        return True

    def result(self, timeout=None):
        if self._error is not None:
            raise self._error
        return self._value


class SerialExecutor:
    """Runs every task at submission, in this process."""

    jobs = 1
    where = "serial"

    def submit(self, fn, *args):
        return _Done(fn, args)

    def close(self):
        pass


class ProcessExecutor:
    """``jobs`` worker processes on this machine."""

    def __init__(self, jobs: int):
        import concurrent.futures
        import multiprocessing

        self.jobs = int(jobs)
        self.where = f"{self.jobs} worker processes"
        self._pool = concurrent.futures.ProcessPoolExecutor(max_workers=self.jobs,
                                                            mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn, *args):
        return self._pool.submit(fn, *args)

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """A ``dask.distributed`` client of the cluster at ``address``."""

    def __init__(self, address: str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise ConfigError("--scheduler", "needs dask.distributed: pip install 'spinstab[dist]'") from None
        try:
            self._client = Client(address, timeout=10)
        except Exception as err:  # unreachable or refused: a user error, said plainly
            raise ConfigError("--scheduler", f"cannot connect to the Dask scheduler at {address!r}: "
                                             f"{type(err).__name__}: {err}") from None
        workers = self._client.scheduler_info().get("workers", {})
        self.jobs = max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
        self.where = f"Dask cluster {address} ({len(workers)} workers)"

    def submit(self, fn, *args):
        return self._client.submit(fn, *args, pure=False)

    def close(self):
        self._client.close()


def executor(jobs: int | None = None, scheduler: str | None = None):
    """The executor for ``--jobs`` / ``--scheduler`` (see the module docstring).

    Parameters
    ----------
    jobs : int, optional
        Worker processes; default :func:`default_jobs`. 1 runs in this process.
    scheduler : str, optional
        Address of a Dask scheduler (overrides ``jobs``).

    Raises
    ------
    ConfigError
        jobs < 1, dask missing, or the scheduler unreachable.
    """
    if scheduler:
        return DaskExecutor(scheduler)
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ConfigError("--jobs", f"must be at least 1, got {jobs}")
    return SerialExecutor() if jobs == 1 else ProcessExecutor(jobs)
