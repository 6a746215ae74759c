"""Run a batch's submissions on a Dask distributed cluster (``grade --dask SCHEDULER_ADDRESS``).

Each worker runs the running half of grading,
:func:`~rootlocus_grader.run.pipeline.execute_submission` (read, sanitize, run in a fresh sandboxed
kernel, retry once if the kernel dies), on the submission's bytes, which the instructor's
process reads and sends: workers need no shared file system, only the kit and bubblewrap
installed. They get the released notebook, the answer variable names and the options, sent to
each worker once, and never a reference value, a check or a solution: the results come back
as the executed notebook and its cell statuses, and the instructor's process judges them and
writes every report, exactly as a local run does (:mod:`rootlocus_grader.run.batch`).

``distributed`` is an optional dependency (the kit's ``dask`` extra); it is imported only when
a cluster is used.

Examples
--------
>>> callable(dask_runner("tcp://127.0.0.1:8786"))
True
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from rootlocus_grader.run.batch import Done, Job, Runner, read_job, settle
from rootlocus_grader.errors import ClusterError
from rootlocus_grader.run.pipeline import Batch, Executed, RunPlan, execute_submission

CONNECT_SECONDS = 30
EXTRA = "dask"


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ClusterError(
            "grading on a Dask cluster needs the 'distributed' package, which is not installed; "
            f"install it with pip install 'rootlocus-kit[{EXTRA}]' (or pip install distributed), "
            "or grade on this machine with --jobs N") from None
    return distributed


def run_remote(plan: RunPlan, raw: bytes, name: str) -> Executed:
    """The task a worker runs: :func:`~rootlocus_grader.run.pipeline.execute_submission`."""
    return execute_submission(plan, raw, name=name)


def dask_runner(address: str) -> Runner:
    """A runner that sends each pending submission to the Dask scheduler at ``address`` and
    judges what comes back in this process.

    Parameters
    ----------
    address
        The scheduler's address, e.g. ``tcp://10.0.0.5:8786``.
    """

    def run(batch: Batch, pending: Sequence[Job], fingerprint: str) -> Iterator[Done]:
        distributed = _distributed()
        try:
            client = distributed.Client(address, timeout=CONNECT_SECONDS,
                                        set_as_default=False)
        except (OSError, TimeoutError, ValueError) as error:
            raise ClusterError(
                f"the Dask scheduler at {address!r} does not answer ({type(error).__name__}: "
                f"{error}); start it (dask scheduler, then dask worker {address} on each "
                "machine) or check the address") from None
        futures: dict[Any, tuple[Job, str]] = {}
        try:
            plans: dict[str, Any] = {}         # one scattered plan per airplane
            for job in pending:
                own = batch.for_student(job.student_id)
                read = read_job(own, job, fingerprint)
                if isinstance(read, Done):
                    yield read
                    continue
                raw, key = read
                if own.variant not in plans:
                    plans[own.variant] = client.scatter(own.plan, broadcast=True, hash=False)
                future = client.submit(run_remote, plans[own.variant], raw, job.name, pure=False,
                                       key=f"rootlocus-grade-{job.name}-{key[:12]}")
                futures[future] = (job, key)
            for future in distributed.as_completed(list(futures), loop=client.loop):
                job, key = futures[future]
                yield settle(batch.for_student(job.student_id), job, key,
                             _outcome(distributed, job, future))
        finally:
            if futures:
                client.cancel(list(futures), force=True)
            client.close()

    return run


def _outcome(distributed: Any, job: Job, future: Any) -> Callable[[], Executed]:
    """``future.result`` with dead workers reported as a :class:`ClusterError`."""

    def result() -> Executed:
        try:
            return future.result()
        except distributed.KilledWorker as error:
            raise ClusterError(
                f"the Dask workers running {job.name!r} died repeatedly ({error}); check the "
                "workers' logs and memory, then run the same command again (finished "
                "submissions are kept)") from None

    return result
