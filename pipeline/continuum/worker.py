"""The verification at the report's pose in a second process, while the report builds everything else.

The worker is started before the pose sweep: it imports, and computes what does not depend on the
pose (``verification.prepare_verification``), while the sweep finds the pose; then it runs the
continuum verification and the frame's mesh study there and sends both back. It is a plain process
and a pipe, so that a report that fails can end it at once (a terminated multiprocessing Pool waits
for, or warns of, what its workers held).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from contextlib import contextmanager, suppress

from tqdm import tqdm

from linkfinger.pipeline.errors import AnalysisError

FRAME_STUDY_LEVELS = 4  # the report's frame mesh study (as `linkfinger converge`'s default)
# the thread-count variables of the worker's numerical libraries (MKL for PARDISO, OpenBLAS, OpenMP)
THREAD_VARIABLES = ("MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")


@contextmanager
def spawn_environment(values: dict[str, str]):
    """Environment variables set for the block (and the processes started in it, which inherit them),
    then restored: unset again, or their earlier values."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _worker_share() -> int:
    return max(1, (os.cpu_count() or 2) // 2)


def worker_threads():
    """While the worker process starts: its libraries get half the cores (unless the user set their
    thread counts). Each would start one thread per core, and beside the busy report process they
    would oversubscribe the machine: on 2 cores the cold report took 1.8 s longer."""
    threads = str(_worker_share())
    return spawn_environment({name: threads for name in THREAD_VARIABLES if name not in os.environ})


@contextmanager
def report_threads():
    """While the worker runs: this process's libraries get the other half of the cores (unless the user
    set any of their thread counts, then they are left as set). On 2 cores, with the three variables
    set to 1 for the whole run, the cold report took 23.5-27.1 s against 26.0-29.3 s (alternating);
    this limit in place of them was within the host's noise (28.0 s against 28.8 s, means of 3).
    OpenBLAS is loaded already (with NumPy), so it is limited in place (``threadpoolctl``); MKL and
    OpenMP, loaded later with PARDISO, read the variables."""
    if any(name in os.environ for name in THREAD_VARIABLES):
        yield
        return
    from threadpoolctl import threadpool_limits

    threads = max(1, (os.cpu_count() or 2) - _worker_share())
    with spawn_environment({name: str(threads) for name in THREAD_VARIABLES}), threadpool_limits(threads):
        yield


def _serve(config, connection) -> None:
    """The worker: prepare, wait for the pose, send ("ok", (verification, frame study)) or ("error",
    exception)."""
    # tqdm's default lock (its bars are created, switched off, in the mesh studies) is a
    # multiprocessing semaphore: killed (the report failed), the worker would leave it registered,
    # and Python would warn of a leaked semaphore at exit. This process has one thread.
    tqdm.set_lock(threading.RLock())
    try:
        # imported here, not by the parent: `linkfinger report` starts the worker before its own imports
        from linkfinger.pipeline.continuum.verification import cached_verification, prepare_verification
        from linkfinger.pipeline.finger.convergence import frame_convergence

        prepare_verification(config, stop=connection.poll)  # until the pose arrives
        pose = connection.recv()
        verified = cached_verification(config, pose)
        reply = ("ok", (verified, frame_convergence(config, pose, FRAME_STUDY_LEVELS, progress=False)))
    except Exception as error:  # reported by the report process, as if raised there
        reply = ("error", error)
    try:
        connection.send(reply)
    except OSError:  # the report process has gone: nobody to tell
        return
    except Exception as error:  # an exception that does not pickle
        with suppress(OSError):
            connection.send(("error", AnalysisError(f"continuum verification failed: {error!r}")))


class VerificationWorker:
    """The parent's side: :meth:`verify` sends the pose, :meth:`result` waits for (the continuum
    verification, the frame's mesh study of FRAME_STUDY_LEVELS levels) there."""

    def __init__(self, config):
        # spawned, not forked: the parent may already run MKL/OpenMP threads (PARDISO), which a fork
        # copies half-initialised
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        with worker_threads():
            self._process = context.Process(target=_serve, args=(config, child), daemon=True,
                                            name="linkfinger continuum verification")
            self._process.start()
        child.close()

    def verify(self, pose) -> None:
        try:
            self._connection.send(tuple(float(v) for v in pose))
        except OSError:  # the worker has already failed and exited: result() says why
            pass

    def result(self) -> tuple:
        try:
            status, value = self._connection.recv()
        except EOFError:
            self._process.join()
            raise AnalysisError(f"the continuum verification's process ended without a result (exit code "
                                f"{self._process.exitcode}; out of memory?)") from None
        if status == "error":
            raise value
        return value

    def stop(self, wait: float) -> None:
        """End the worker: let it exit for up to ``wait`` s, then kill it."""
        self._process.join(timeout=wait)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
        self._connection.close()


@contextmanager
def verification_worker(config):
    """A started :class:`VerificationWorker`, ended when the block is left: at once if the block
    failed, else once it has exited (it has sent its result). In the block this process's numerical
    libraries use the cores the worker's do not (``report_threads``)."""
    worker = VerificationWorker(config)
    try:
        with report_threads():
            yield worker
    except BaseException:
        worker.stop(wait=0.0)
        raise
    worker.stop(wait=10.0)
