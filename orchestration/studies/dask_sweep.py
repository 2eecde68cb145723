"""Sweeps as Dask tasks (docs/architecture.md §6, *Sweeps*): a local cluster or an existing scheduler.

:func:`dask_client` connects to a scheduler given by address (``tcp://host:8786``) or starts a
:class:`distributed.LocalCluster` of ``workers`` processes with one thread each on the loopback
interface (no dashboard). :func:`run_tasks` submits one task per key and yields each outcome as
it completes:

* every task is submitted with an explicit, deterministic key (``pure=False`` does not apply:
  the key names the work), so a key is computed at most once per scheduler;
* a task whose worker dies is rescheduled by the scheduler on another worker (up to
  ``distributed.scheduler.allowed-failures`` deaths); a task that *raises* is retried
  ``retries`` times (``Client.submit(retries=...)``);
* outcomes come from ``distributed.as_completed``, so a progress bar can count them.

What a task does with its result (its own file) is the caller's business.

Signals (:mod:`navgame.orchestration.signals`): while a sweep waits for its tasks a signal ends
the wait at once; the cluster is closed (the runs in progress are dropped: every run file is
written whole or not at all) and :class:`~navgame.orchestration.signals.Interrupted` says how
many runs are kept and that the same command resumes.
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Callable, Iterator

from ..errors import InvalidInputError
from ..signals import POLICY, Interrupted

__all__ = ["CONNECT_TIMEOUT_S", "DEFAULT_RETRIES", "dask_client", "Outcome", "progress_bar",
           "run_recorded_tasks", "run_sweep_tasks", "run_tasks", "Task"]

#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT_S = 20
#: Retries of a task that raised (worker deaths are handled by the scheduler itself).
DEFAULT_RETRIES = 2


@dataclass(frozen=True)
class Task:
    """One unit of work: ``function(*args)`` under a unique ``key``."""

    key: str
    function: Callable
    args: tuple


@dataclass(frozen=True)
class Outcome:
    """What became of a task: its result, or the exception it ended with."""

    key: str
    result: Any = None
    error: BaseException | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


@contextmanager
def dask_client(scheduler: str | None = None, workers: int = 2) -> Iterator[Any]:
    """A ``distributed.Client``: on ``scheduler`` if given, else on a new local cluster.

    Dask's own log goes to stderr at level ``error`` unless ``DASK_LOGGING__DISTRIBUTED`` says
    otherwise: a cluster closed by a signal would else print a warning per cancelled task around
    navgame's one line (the worker processes read the variable when they start)."""
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
    from distributed import Client, LocalCluster
    if scheduler:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise InvalidInputError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    if workers < 1:
        raise InvalidInputError(f"--workers {workers}: must be >= 1")
    with _workers_ignoring_sigint():
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
    with cluster, Client(cluster) as client:
        yield client


@contextmanager
def _workers_ignoring_sigint() -> Iterator[None]:
    """Processes started within the block ignore SIGINT: a terminal's Ctrl-C goes to the whole
    process group, and Dask's worker processes would each die of it with a traceback; the
    sweep's own process stops them (it closes the cluster). The children inherit the ignored
    disposition (a signal mask is not inherited: spawned processes start unblocked, measured),
    and so do the workers their nannies start later. In this process SIGINT is also blocked for
    the block: Linux keeps a blocked signal pending even while it is ignored, so a Ctrl-C meanwhile
    reaches the restored handler after the block instead of being lost."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def run_recorded_tasks(tasks: list[Task], run_ids: dict[str, str], runs_dir, write_run_file,
                       scheduler: str | None, workers: int, retries: int, progress,
                       records: dict, failures: dict) -> None:
    """Run ``tasks`` whose results are run records (each task writes ``runs_dir/<run id>.json``).

    ``run_ids`` maps task key -> run id. A finished task's record goes into ``records``; when its
    file is not there (the worker's disk is not this one) ``write_run_file(runs_dir, record)``
    writes it here. A failed task's error goes into ``failures``.
    """
    with dask_client(scheduler, workers) as client:
        for outcome in run_tasks(client, tasks, retries, progress):
            run_id = run_ids[outcome.key]
            if outcome.ok:
                if not (runs_dir / f"{run_id}.json").exists():
                    write_run_file(runs_dir, outcome.result)
                records[run_id] = outcome.result
            else:
                failures[run_id] = f"{type(outcome.error).__name__}: {outcome.error}"


def run_tasks(client, tasks: list[Task], retries: int = DEFAULT_RETRIES,
              progress: Callable[[Outcome], None] | None = None) -> list[Outcome]:
    """Submit ``tasks`` and return their outcomes in completion order.

    Keys must be unique; ``progress(outcome)`` is called as each task finishes.
    """
    from distributed import as_completed
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("task keys must be unique")
    futures = {client.submit(t.function, *t.args, key=t.key, retries=retries, pure=False): t.key
               for t in tasks}
    outcomes = []
    for future in as_completed(list(futures)):
        key = futures[future]
        if future.status == "finished":
            outcome = Outcome(key, result=future.result())
        elif future.status == "error":
            outcome = Outcome(key, error=future.exception())
        else:
            outcome = Outcome(key, error=RuntimeError(f"task {key} ended {future.status}"))
        outcomes.append(outcome)
        future.release()
        if progress is not None:
            progress(outcome)
    return outcomes


def progress_bar(total: int, initial: int, enabled: bool, label: str):
    """A tqdm bar counting finished runs: ``(update(outcome), close())``; no-ops when disabled."""
    if not enabled:
        return lambda outcome: None, lambda: None
    from tqdm import tqdm
    bar = tqdm(total=total, initial=initial, unit="run", desc=label, mininterval=0.5)
    return (lambda outcome: bar.update(1)), bar.close


def run_sweep_tasks(tasks: list[Task], run_ids: dict[str, str], runs_dir, *, scheduler: str | None,
                    workers: int, retries: int, records: dict, failures: dict, engine: str,
                    progress: tuple[int, int, bool, str]) -> None:
    """:func:`run_recorded_tasks` with what every sweep does around it: with the ``fmu`` engine on
    a local cluster the FMUs are built once, before the workers need them; a progress bar
    (``progress`` = total, already done, enabled, label) counts the finished runs."""
    if not tasks:
        return
    if engine == "fmu" and scheduler is None:
        from navgame.fmus.builder import DEFAULT_MAX_TARGETS

        from ..cosim.fmu_cache import ensure_fmus
        ensure_fmus(DEFAULT_MAX_TARGETS)
    from .store import write_run_file
    total, label = progress[0], progress[3]
    update, close = progress_bar(*progress)
    try:
        with POLICY.phase(f"the {label} sweep", "abort"):
            run_recorded_tasks(tasks, run_ids, runs_dir, write_run_file, scheduler, workers, retries,
                               update, records, failures)
    except Interrupted as exc:
        kept = sum(1 for run_id in set(run_ids.values()) | set(records)
                   if (runs_dir / f"{run_id}.json").is_file())
        raise exc.with_detail(f"{kept} of {total} {label} runs finished and are kept in {runs_dir}; "
                              f"run the same command again to resume") from None
    finally:
        close()
