"""Where the runs execute: local worker processes (a dead worker costs only its run) or dask.distributed."""

import multiprocessing
import os
import signal
import sys
import threading
import time
from pathlib import Path

from .runs import execute, worker_exit

#: What a worker sends when it holds its task, unpickled: the run's timeout counts from here, so a
#: worker's start-up and the imports its task's unpickling triggers (the run function's module) are
#: not charged to the run. A loaded machine otherwise spends a short timeout on them.
_STARTED = "started"
#: A worker that has not said it started within this long after its task was sent is hung in its
#: start-up (an import that never returns): it is killed like a run that timed out.
START_ALLOWANCE_S = 120.0


def _worker_loop(conn, inherited=(), forked=False):
    """A local worker process: receive (function, run_id, scenario, fmu_dir), send back the row.

    ``inherited``: descriptors a forked worker got of the parent's that are not its own: the
    parent's ends of the pipes (its own and the other workers') and the results file with its
    lock. Closed at once: while any copy of the parent's end is open, a worker whose campaign was
    killed would wait on its pipe forever instead of reading EOF, and a copy of the lock would keep
    the results file locked. A forked worker also runs no exit handlers (it ends in os._exit): what
    they would do is done here when the loop ends (:func:`.runs.worker_exit`)."""
    own = conn.fileno()
    for fd in inherited:
        if fd == own:
            continue
        try:
            os.close(fd)
        except OSError:
            pass
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's business
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # (a fork would keep the campaign's handler)
    try:
        _serve(conn)
    finally:
        if forked:
            worker_exit()


def _serve(conn):
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        try:
            conn.send(_STARTED)
        except (BrokenPipeError, OSError):
            return
        row = execute(*task)
        try:
            conn.send(row)
        except (BrokenPipeError, OSError):  # the campaign is gone: nothing to report to
            return


def start_method():
    """How a worker starts: "fork" on Linux while this process runs one Python thread, else "spawn".

    A forked worker inherits the parent's imports (numpy, fmpy, the campaign code: ~0.2 s of a
    spawned worker's ~0.3 s start, which 1-s runs cannot amortize; docs/performance.md). fork is
    unsafe in a process with other threads (a lock one of them holds stays held in the child): a
    Jupyter kernel or a dask client get spawn, as every start did before (the campaign's own
    progress bar runs no thread, :func:`.runner._progress_bar`). Threads of native libraries are
    not counted: numpy's OpenBLAS pool is one, and OpenBLAS re-creates it in a forked child (Python
    3.12 counts them and warns at each fork; the project's interpreter is 3.11, pyproject). macOS
    lists fork but its system libraries are not fork-safe (Python spawns there by default):
    spawn. FMU instances the parent holds are not the child's to use (``servoaxis.sim.master``
    drops them in a forked child)."""
    if (
        sys.platform.startswith("linux")
        and threading.active_count() == 1
        and "fork" in multiprocessing.get_all_start_methods()
    ):
        return "fork"
    return "spawn"


class LocalPool:
    """N worker processes, one run each at a time, so a dead worker is pinned on its run.

    (concurrent.futures.ProcessPoolExecutor marks the whole pool broken when
    one worker dies and fails every pending future with it.)

    ``context``: the multiprocessing start method of every worker; None (default): chosen at each
    start by :func:`start_method`. ``close_in_workers``: a function giving the descriptors of the
    parent's that a forked worker closes at once (the results file's), asked at each start (the
    file is reopened when a row widens its header).
    """

    def __init__(self, n, context=None, close_in_workers=None):
        self.context = context
        self.close_in_workers = close_in_workers or (lambda: ())
        self.n = n
        self.workers = []
        try:
            for _ in range(n):  # one by one: a forked worker closes the pipes of those before it
                self.workers.append(self._start())
        except BaseException:
            self.close(kill=True)
            raise

    def _start(self):
        method = self.context or start_method()
        ctx = multiprocessing.get_context(method)
        parent, child = ctx.Pipe()
        inherited = ()
        if method == "fork":
            inherited = (
                parent.fileno(),
                *(w["conn"].fileno() for w in self.workers if not w["conn"].closed),
                *self.close_in_workers(),
            )
        proc = ctx.Process(target=_worker_loop, args=(child, inherited, method == "fork"), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "task": None, "sent": None, "started": None}

    def run(self, tasks, on_result, timeout=None):
        """Run ``tasks`` (list of (key, payload)); call ``on_result(key, row_or_None, error)``.

        ``on_result`` may return a new (key, payload) to queue (a retry).
        """
        from multiprocessing.connection import wait

        queue = list(tasks)[::-1]
        while queue or any(w["task"] for w in self.workers):
            for i, w in enumerate(self.workers):
                if w["task"] is None and queue:
                    key, payload = queue.pop()
                    try:
                        w["conn"].send(payload)
                    except (BrokenPipeError, OSError):
                        self._replace(i)
                        queue.append((key, payload))
                        continue
                    w["task"], w["sent"], w["started"] = key, time.monotonic(), None
            busy = [w for w in self.workers if w["task"]]
            handles = [w["conn"] for w in busy] + [w["proc"].sentinel for w in busy]
            ready = set(wait(handles, timeout=1.0))
            for i, w in enumerate(self.workers):
                if not w["task"]:
                    continue
                key, row, error = w["task"], None, None
                if w["conn"] in ready or w["proc"].sentinel in ready:
                    row = self._receive(w)
                    if row is None:
                        if w["proc"].sentinel in ready or not w["proc"].is_alive():
                            w["proc"].join(1.0)
                            error = _death_message(w["proc"].exitcode)
                        else:
                            continue
                elif timeout and _overdue(w, timeout, time.monotonic()):
                    w["proc"].kill()
                    w["proc"].join(5.0)
                    error = f"timeout after {timeout:g} s (worker killed)"
                else:
                    continue
                w["task"] = None
                if error:
                    self._replace(i)
                again = on_result(key, row, error)
                if again:
                    queue.append(again)

    @staticmethod
    def _receive(w):
        """The worker's row, or None; a start message starts the run's clock."""
        try:
            while w["conn"].poll():
                message = w["conn"].recv()
                if message == _STARTED:
                    w["started"] = time.monotonic()
                    continue
                return message
        except (EOFError, OSError):
            pass
        return None

    def _replace(self, i):
        w = self.workers[i]
        try:
            w["conn"].close()
        except OSError:
            pass
        if w["proc"].is_alive():
            w["proc"].kill()
        w["proc"].join(5.0)
        self.workers[i] = self._start()

    def close(self, kill=False):
        """Stop the workers: after their current run, or at once with ``kill``."""
        for w in self.workers:
            if kill:
                w["proc"].kill()
                continue
            try:
                w["conn"].send(None)
            except (BrokenPipeError, OSError):
                pass
        for w in self.workers:
            w["proc"].join(5.0)
            if w["proc"].is_alive():
                w["proc"].kill()
                w["proc"].join()


def _overdue(w, timeout, now):
    """Has worker ``w``'s run exceeded ``timeout`` since it started, or its start the allowance?"""
    if w["started"] is None:
        return now - w["sent"] > max(START_ALLOWANCE_S, timeout)
    return now - w["started"] > timeout


def _terminate_as_exit():
    """SIGTERM raises SystemExit (so the workers are stopped); returns the previous handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise SystemExit(128 + signum)

    return signal.signal(signal.SIGTERM, handler)


def _death_message(code):
    if code is None:
        return "worker died"
    if code < 0:
        try:
            return f"worker died from signal {signal.Signals(-code).name}"
        except ValueError:
            return f"worker died from signal {-code}"
    return f"worker exited with code {code}"


def _fmu_bundle(fmu_dir):
    """The FMUs of ``fmu_dir`` as {file name: bytes}, or None if there are none."""
    folder = Path(fmu_dir)
    files = sorted(folder.glob("*.fmu")) if folder.is_dir() else []
    return {f.name: f.read_bytes() for f in files} or None


def _run_dask(scheduler, items, on_result, ship_fmus, fmu_dir, run_function):
    from distributed import Client, as_completed
    from distributed.scheduler import KilledWorker

    client = Client(scheduler) if isinstance(scheduler, str) else scheduler
    try:
        target = fmu_dir
        if ship_fmus:
            bundle = _fmu_bundle(fmu_dir)
            if bundle:
                target = client.scatter([bundle], broadcast=True, hash=False)[0]
        attempt = {}

        def submit(key):
            attempt[key] = attempt.get(key, 0) + 1
            run_id, scenario = items[key]
            return client.submit(
                execute,
                run_function,
                run_id,
                scenario,
                target,
                key=f"servoaxis-run-{run_id}-{attempt[key]}-{time.time_ns()}",
                pure=False,
                retries=0,
            )

        futures = {}
        for key in items:
            futures[submit(key)] = key
        ac = as_completed(list(futures))
        for fut in ac:
            key = futures.pop(fut)
            row, error, final = None, None, False
            try:
                row = fut.result()
            except KilledWorker as exc:
                # the scheduler has already re-run it on allowed-failures workers
                error, final = f"worker died (dask KilledWorker: {exc})", True
            except Exception as exc:  # noqa: BLE001 - lost worker/connection: retried below
                error = f"{type(exc).__name__}: {exc}"
            fut.release()
            again = on_result(key, row, error, final=final)
            if again:
                new = submit(key)
                futures[new] = key
                ac.add(new)
    finally:
        if isinstance(scheduler, str):
            client.close()
