"""Independent pieces of work run here, in worker processes or as Ray tasks, gathered the same way.

``executor(jobs, ray_address)`` gives an object with ``submit(function, *args) -> Future``
(a ``concurrent.futures.Future``) and ``capacity`` (how many calls run at once):

- ``ray_address`` given: every call is a Ray task on that cluster (one CPU each), ``capacity``
  the cluster's CPUs. ``"local"`` starts a Ray runtime on this machine (stopped at the end);
  ``"auto"`` joins the one ``ray start`` made here; ``HOST:PORT`` (the head's GCS port, 6379
  by default) or ``ray://HOST:10001`` (Ray Client) joins a remote cluster, whose nodes must
  have this package installed at the same version. If this process is already connected to
  Ray (``ray.init`` called before), that connection is used and left open.
- else ``jobs`` > 1: a ``ProcessPoolExecutor`` of that many workers, which ignore SIGINT: on
  Ctrl-C the main process terminates them (``PoolExecutor.cancel_pending``), so none is left
  running;
- else: each call runs at once, in this process, when it is submitted.

Ray is imported only when ``ray_address`` is given; without Ray installed that is a
``DependencyNotInstalled`` error with the pip command. An address is checked before
``ray.init`` is trusted with it: nothing listening there is an error within
``PROBE_TIMEOUT`` seconds, and a port that answers without being a Ray head (where ``ray.init``
retries for minutes) is an error within ``CONNECT_TIMEOUT`` seconds, measured by a trial
connection in a child process that is killed at the deadline.

``gather(futures)`` yields ``(key, result)`` as the calls finish, a ``CellFailure`` in place
of the result of a call that raised (or whose worker died), so one bad cell does not lose the
others. The benchmark (one cell per robot × scenario × controller block on Ray) and the
tuning driver (``baselines.tune``) use this module; a robustness sweep (issue 10) would
submit its (robot, plant error, controller) cells the same way.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import re
import signal
import socket
import subprocess
import sys
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from gymnasium.error import DependencyNotInstalled

RAY_PIP = 'pip install "mobile-envs[distributed]"'
PROBE_TIMEOUT = 5.0  # [s] for a TCP connection to HOST:PORT
CONNECT_TIMEOUT = 30.0  # [s] for a trial ray.init in a child process
STOP_TIMEOUT = 2.0  # [s] a terminated worker has to exit before it is killed
ADDRESS_FORM = re.compile(r"^(?:ray://)?(?P<host>\[[0-9a-fA-F:]+\]|[^:/\s]+):(?P<port>\d{1,5})$")
_PROBE = (
    "import sys, ray\n"
    "ray.init(address=sys.argv[1], logging_level='error', log_to_driver=False)\n"
    "ray.shutdown()\n"
)


@dataclass(frozen=True)
class CellFailure:
    """A call that raised: ``error`` is the exception's type and message on one line."""

    error: str

    @classmethod
    def of(cls, error: BaseException) -> CellFailure:
        """The failure of ``error``; a Ray task's error is reported by its cause."""
        cause = getattr(error, "cause", None) or error
        message = " ".join(str(cause).split())
        return cls(f"{type(cause).__name__}: {message}" if message else type(cause).__name__)


def import_ray() -> Any:
    """The ``ray`` module, or ``DependencyNotInstalled`` with the pip command."""
    try:
        import ray
    except ImportError:
        raise DependencyNotInstalled(f"--ray-address needs Ray, which is not installed: {RAY_PIP}") from None
    return ray


def check_address(address: str) -> None:
    """Raise ``ValueError`` unless a Ray cluster accepts connections at ``address`` (bounded time).

    ``"local"`` is always fine; ``"auto"`` and ``[ray://]HOST:PORT`` are tried with a trial
    connection in a child process (``CONNECT_TIMEOUT``), after a TCP probe of HOST:PORT
    (``PROBE_TIMEOUT``).
    """
    if address == "local":
        return
    if address != "auto":
        match = ADDRESS_FORM.match(address)
        if match is None:
            raise ValueError(
                f"--ray-address must be local, auto, HOST:PORT or ray://HOST:PORT, got {address!r}"
            )
        host, port = match["host"].strip("[]"), int(match["port"])
        try:
            with socket.create_connection((host, port), timeout=PROBE_TIMEOUT):
                pass
        except OSError as error:
            reason = "timed out" if isinstance(error, TimeoutError) else (error.strerror or str(error))
            raise ValueError(
                f"--ray-address {address}: nothing answers at {host}:{port} ({reason}, within {PROBE_TIMEOUT:g} s); "
                f"start a cluster with 'ray start --head --port {port}' there, or use --ray-address local"
            ) from None
    try:
        result = subprocess.run(
            [sys.executable, "-c", _PROBE, address], capture_output=True, text=True, timeout=CONNECT_TIMEOUT
        )
    except subprocess.TimeoutExpired:
        raise ValueError(
            f"--ray-address {address}: no Ray cluster accepted a connection within {CONNECT_TIMEOUT:g} s "
            "(is it the head node's GCS port, 6379 by default, or ray://HOST:10001 for Ray Client?)"
        ) from None
    if result.returncode != 0:
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        raise ValueError(f"--ray-address {address}: Ray could not connect: {lines[-1] if lines else 'no message'}")


class InlineExecutor:
    """Runs each call at once, in this process; its future is already done."""

    capacity = 1

    def submit(self, function: Callable[..., Any], *args: Any) -> concurrent.futures.Future:
        future: concurrent.futures.Future = concurrent.futures.Future()
        try:
            future.set_result(function(*args))
        except Exception as error:  # reported through the future, as a worker's would be
            future.set_exception(error)
        return future

    def cancel_pending(self) -> None:
        """Nothing is ever pending."""

    def close(self) -> None:
        """Nothing to release."""


def _ignore_interrupt() -> None:
    """A worker's initializer: SIGINT (Ctrl-C reaches the whole process group) is the main process's
    to handle; it stops the workers itself (``PoolExecutor.cancel_pending``)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class PoolExecutor:
    """``jobs`` worker processes (``concurrent.futures.ProcessPoolExecutor``)."""

    def __init__(self, jobs: int) -> None:
        self.capacity = jobs
        self.stopped = False
        # "spawn", not fork: a forked worker of a process whose torch or JAX thread pools are running
        # (a caller that loaded an agent, e.g. a test session) can hang on a lock it inherited.
        context = multiprocessing.get_context("spawn")
        self.pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=jobs, mp_context=context, initializer=_ignore_interrupt
        )

    def submit(self, function: Callable[..., Any], *args: Any) -> concurrent.futures.Future:
        return self.pool.submit(function, *args)

    def cancel_pending(self) -> None:
        """Drop the calls not yet started and stop the running ones: the workers are terminated
        (SIGTERM, then SIGKILL after ``STOP_TIMEOUT`` s), so Ctrl-C leaves no process behind."""
        processes = list((getattr(self.pool, "_processes", None) or {}).values())  # no public handle in 3.11
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(STOP_TIMEOUT)
            if process.is_alive():
                process.kill()
                process.join(STOP_TIMEOUT)
        self.stopped = True

    def close(self) -> None:
        """Wait for the workers to finish and stop them (at once if they were stopped)."""
        self.pool.shutdown(wait=not self.stopped)


class RayExecutor:
    """Each call a Ray task of one CPU on the connected cluster; ``owned``: this object started the
    connection (``ray.init``) and ends it on ``close``."""

    def __init__(self, ray: Any, owned: bool = False) -> None:
        self.ray, self.owned = ray, owned
        self.capacity = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._remotes: dict[Callable[..., Any], Any] = {}
        self._refs: list[Any] = []

    def submit(self, function: Callable[..., Any], *args: Any) -> concurrent.futures.Future:
        remote = self._remotes.get(function)
        if remote is None:
            remote = self._remotes[function] = self.ray.remote(num_cpus=1)(function)
        ref = remote.remote(*args)
        self._refs.append(ref)
        return ref.future()

    def cancel_pending(self) -> None:
        """Cancel the tasks that have not finished."""
        for ref in self._refs:
            with contextlib.suppress(Exception):
                self.ray.cancel(ref)

    def close(self) -> None:
        """End the connection if this object started it."""
        if self.owned:
            self.ray.shutdown()


Executor = InlineExecutor | PoolExecutor | RayExecutor


def open_executor(jobs: int = 1, ray_address: str | None = None, num_cpus: int | None = None) -> Executor:
    """The executor for ``jobs`` / ``ray_address`` (module docstring); ``close()`` it after use."""
    if ray_address is None:
        return PoolExecutor(jobs) if jobs > 1 else InlineExecutor()
    ray = import_ray()
    check_address(ray_address)
    started = not ray.is_initialized()
    if started:
        options: dict[str, Any] = {"logging_level": "warning"}
        if ray_address == "local":
            options.update(include_dashboard=False, num_cpus=num_cpus)
        try:
            ray.init(address=ray_address, **options)
        except ConnectionError as error:
            raise ValueError(f"--ray-address {ray_address}: Ray could not connect: {error}") from None
    return RayExecutor(ray, owned=started)


@contextlib.contextmanager
def executor(jobs: int = 1, ray_address: str | None = None, num_cpus: int | None = None) -> Iterator[Executor]:
    """``open_executor(...)`` as a context: closed on exit, and on an exception (Ctrl-C included)
    the calls not yet finished are cancelled. ``num_cpus`` limits a runtime started by
    ``ray_address="local"`` (default: all cores)."""
    pool = open_executor(jobs, ray_address, num_cpus)
    try:
        yield pool
    except BaseException:
        pool.cancel_pending()
        raise
    finally:
        pool.close()


def gather(futures: Mapping[concurrent.futures.Future, Any]) -> Iterator[tuple[Any, Any]]:
    """``(futures[f], result or CellFailure)`` for every future, in the order they finish."""
    pending = set(futures)
    while pending:
        done, pending = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
        for future in done:
            try:
                outcome = future.result()
            except Exception as error:
                outcome = CellFailure.of(error)
            yield futures[future], outcome


def add_ray_argument(parser: Any, what: str) -> None:
    """``--ray-address ADDRESS`` on a sub-command whose ``what`` runs as Ray tasks."""
    parser.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDRESS",
        help=(
            f"run {what} as Ray tasks: 'local' starts a Ray runtime on this machine, 'auto' joins the one "
            "'ray start' made here, HOST:PORT or ray://HOST:PORT a cluster's head (needs "
            f"{RAY_PIP}; default: no Ray)"
        ),
    )
