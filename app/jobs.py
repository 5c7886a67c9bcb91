"""Off-the-event-loop work of the dashboard: compute processes for the solver, threads to draw.

The solver's stages (:func:`app.compute.view_data`, :func:`app.compute.export_tables`)
run in a small pool of compute **processes** shared by all sessions of a server
process, so a long computation (a monobloc track's waves, a noise spectrum) holds
neither the server's event loop nor its GIL: other sessions stay live. Their
results (frozen dataclasses, dicts of arrays) come back pickled and are drawn into
HoloViews objects in **one drawing thread** (:func:`draws`: drawing holds the
interpreter lock, more threads would only take it from the event loop more often),
then shown on the event loop. The compute processes run ``COMPUTE_NICE`` nicer than
the server process, so its event loop goes first when the cores are busy.

Settings (environment): ``RAILMODEL_COMPUTE_PROCS`` compute processes (default 2;
0 computes in threads of the server process, as before), ``RAILMODEL_COMPUTE_THREADS``
export threads (and computing ones with 0 processes; default 4). A compute process runs in the server's file
mode (:func:`railmodel.files.set_server_mode`) with the uploads a job names sent
along; it follows :func:`app.compute.clear` of the server (cache generation). A
process that dies (out of memory, killed) fails the jobs it held with a message
and the pool is started again for the next job.
"""

from __future__ import annotations

import os
import signal
import threading
from collections import OrderedDict
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context

from railmodel import files
from railmodel.errors import InputError

from . import compute, inputs

__all__ = ["ENV_PROCS", "ENV_THREADS", "COMPUTE_NICE", "threads", "draws", "processes",
           "call", "view", "warm",
           "wait_warm", "shutdown", "procs_wanted", "worker_pids", "run", "result"]

ENV_PROCS = "RAILMODEL_COMPUTE_PROCS"
ENV_THREADS = "RAILMODEL_COMPUTE_THREADS"
#: compute processes run this much nicer than the server process (its event loop first)
COMPUTE_NICE = 5

_LOCK = threading.Lock()
_THREADS: ThreadPoolExecutor | None = None
_DRAWS: ThreadPoolExecutor | None = None
_PROCS = None  # the _Pool of this process (a forked server worker starts its own)


def _env_int(name: str, default: int, low: int, high: int) -> int:
    raw = os.environ.get(name, "").strip()
    if not raw:
        return default
    try:
        v = int(raw)
    except ValueError:
        raise InputError(name, raw, f"an integer in [{low}, {high}]") from None
    if not low <= v <= high:
        raise InputError(name, raw, f"an integer in [{low}, {high}]")
    return v


def procs_wanted() -> int:
    """Compute processes (``RAILMODEL_COMPUTE_PROCS``, default 2, 0: threads only)."""
    return _env_int(ENV_PROCS, 2, 0, 16)


def threads() -> ThreadPoolExecutor:
    """Threads of the server process for drawing, exports and (with 0 compute
    processes) computing; shared by all sessions."""
    global _THREADS
    with _LOCK:
        if _THREADS is None:
            _THREADS = ThreadPoolExecutor(max_workers=_env_int(ENV_THREADS, 4, 1, 32),
                                          thread_name_prefix="railmodel-compute")
        return _THREADS


def _watch_parent(parent: int, period_s: float = 1.0) -> None:
    """In a compute process: end it as soon as the server that started it is gone (killed,
    or ended without closing its pool), so no orphan keeps computing or keeps the server's
    stdout pipe open. A polling thread, not prctl(PR_SET_PDEATHSIG): that signal follows
    the thread that started the process, and pool processes are started from short-lived
    threads."""
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(period_s)
        os._exit(0)

    threading.Thread(target=watch, name="railmodel-parent-watch", daemon=True).start()


def _init_worker(server_mode: bool, parent: int | None = None) -> None:
    # a Ctrl-C in the terminal reaches the whole process group: the server ends the pool
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is not None:
        _watch_parent(parent)
    files.set_server_mode(server_mode)
    compute.picklable()
    # below the server process: its event loop (pages, health checks, every session's
    # messages) goes first when the cores are busy; computing is the background work
    try:
        os.nice(COMPUTE_NICE)
    except OSError:  # not allowed here: the same priority
        pass


def _run(fn, args: tuple, generation: int, uploads: dict):
    """In a compute process: one job."""
    compute.follow_generation(generation)
    if uploads:
        inputs.adopt_uploads(uploads)
    return fn(*args)


def _warm_job(views: tuple) -> int:
    """In a compute process: the default FE wheel's modes, the default views and the
    presets' rail radiation."""
    from .state import AppState

    st = AppState()
    grid = (float(st.fmin), float(st.fmax), int(st.n))
    snap = {"key": st.key, "grid": grid, "rkey": None, "classical": st.classical,
            "shape_frequency": st.shape_frequency}
    compute.warm_wheel()  # the default noise view needs them (noise.wheel_model = fe)
    for name in views:
        compute.view_data(name, snap)
    compute.warm_radiation()
    return os.getpid()


class _Worker:
    """One compute process (a one-process pool) and what the server knows of it."""

    def __init__(self) -> None:
        self.pool = ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"),
                                        initializer=_init_worker,
                                        initargs=(files.server_mode(), os.getpid()))
        self.busy = 0  # jobs sent and not done
        self.keys: OrderedDict = OrderedDict()  # track keys it computed lately (cache)


class _Pool:
    """The compute processes: a job goes to an idle process that computed its track
    lately (its caches hold the waves), else to any idle process, else to the one
    that knows the track or the least busy one."""

    def __init__(self, n: int) -> None:
        self.workers = [_Worker() for _ in range(n)]
        self.lock = threading.Lock()
        self.pid = os.getpid()

    def pick(self, key) -> _Worker:
        with self.lock:
            ws = self.workers
            idle = [w for w in ws if w.busy == 0]
            w = next((w for w in idle if key in w.keys), None) or \
                (min(idle, key=lambda w: len(w.keys)) if idle else None) or \
                next((w for w in ws if key in w.keys), None) or min(ws, key=lambda w: w.busy)
            w.busy += 1
            if key is not None:
                w.keys[key] = True
                w.keys.move_to_end(key)
                while len(w.keys) > compute.CACHE_SIZE:
                    w.keys.popitem(last=False)
            return w

    def submit(self, key, fn, *args) -> Future:
        return self._submit_to(self.pick(key), fn, *args)

    def _submit_to(self, w: _Worker, fn, *args) -> Future:
        """``fn(*args)`` on ``w`` (its ``busy`` already counts it)."""
        try:
            fut = w.pool.submit(fn, *args)
        except BaseException:
            with self.lock:
                w.busy -= 1
            raise

        def done(_f, w=w) -> None:
            with self.lock:
                w.busy -= 1
        fut.add_done_callback(done)
        return fut

    def heal(self) -> None:
        """Replace the processes that died (their pools are broken), warmed at once."""
        fresh = []
        with self.lock:
            for i, w in enumerate(self.workers):
                if getattr(w.pool, "_broken", False):
                    w.pool.shutdown(wait=False, cancel_futures=True)
                    self.workers[i] = nw = _Worker()
                    nw.busy = 1
                    fresh.append(nw)
        for nw in fresh:
            self._submit_to(nw, _warm_job, compute.VIEWS)

    def shutdown(self, wait: bool = True) -> None:
        for w in self.workers:
            w.pool.shutdown(wait=wait, cancel_futures=True)


def processes() -> "_Pool | None":
    """The compute processes (started on first use), or None with 0 wanted."""
    global _PROCS
    n = procs_wanted()
    if n == 0:
        return None
    with _LOCK:
        if _PROCS is not None and _PROCS.pid != os.getpid():
            _PROCS = None  # inherited through a fork (--num-procs): not ours to use
        if _PROCS is None:
            compute.picklable()
            _PROCS = _Pool(n)
        return _PROCS


def _route_key(args: tuple):
    """The track a job computes (its snapshot's or configuration's), for cache affinity."""
    for a in args:
        key = a.get("key") if isinstance(a, dict) else a if isinstance(a, tuple) else None
        if key is not None:
            try:
                return compute.track_key(key)
            except Exception:
                return None
    return None


def call(fn, *args) -> Future:
    """``fn(*args)`` in a compute process (``fn`` a module-level function of
    :mod:`app.compute`; arguments and result picklable), or in a thread with 0
    compute processes. A Future."""
    for attempt in (0, 1):
        pool = processes()
        if pool is None:
            return threads().submit(fn, *args)
        try:
            return pool.submit(_route_key(args), _run, fn, args, compute.generation(),
                               inputs.uploads_in(args))
        except (BrokenProcessPool, RuntimeError):  # a dead process, or shut down
            pool.heal()
    raise RuntimeError("the compute processes could not be started")


def result(fn, *args, timeout: float | None = None):
    """``fn(*args)`` computed in a compute process and waited for (in a thread of the
    server: an export); computed right here with 0 compute processes."""
    if processes() is None:
        return fn(*args)
    return call(fn, *args).result(timeout=timeout)


def draws() -> ThreadPoolExecutor:
    """The one thread of the server process that draws the views' HoloViews objects for
    every session: drawing is Python work under the interpreter lock, so more threads
    draw no faster and take the lock from the event loop more often (a health check
    and every session's messages wait for it)."""
    global _DRAWS
    with _LOCK:
        if _DRAWS is None:
            _DRAWS = ThreadPoolExecutor(max_workers=1, thread_name_prefix="railmodel-draw")
        return _DRAWS


def _chain(src: Future, dst: Future, then=None, executor=None) -> None:
    """When ``src`` is done: its result (through ``then`` in a thread of ``executor``,
    :func:`threads` unless given) into ``dst``."""
    def done(f: Future) -> None:
        exc = f.exception()
        if exc is not None:
            if isinstance(exc, BrokenProcessPool):
                with _LOCK:
                    pool = _PROCS
                if pool is not None:
                    # not here: this callback runs in the pool's manager thread, which (on
                    # Python 3.13) holds the pool's shutdown lock while it fails the futures,
                    # and heal() shuts that pool down: a deadlock. A thread of its own heals.
                    threading.Thread(target=pool.heal, name="railmodel-heal",
                                     daemon=True).start()
                exc = RuntimeError("a compute process ended unexpectedly (out of memory?); "
                                   "change a value to try again")
            dst.set_exception(exc)
        elif then is None:
            dst.set_result(f.result())
        else:
            def step():
                try:
                    dst.set_result(then(f.result()))
                except BaseException as e:  # noqa: BLE001 - handed to the caller
                    dst.set_exception(e)
            (executor or threads()).submit(step)
    src.add_done_callback(done)


def run(fn, *args, then=None, executor=None) -> Future:
    """:func:`call`, then ``then(result)`` in a thread of the server (of ``executor``,
    :func:`threads` unless given): one Future."""
    out: Future = Future()
    _chain(call(fn, *args), out, then, executor)
    return out


def view(name: str, snap: dict, draw) -> Future:
    """The compute results of view ``name`` (:func:`app.compute.view_data`) from a
    compute process, drawn by ``draw(name, snap, data)`` in the drawing thread
    (:func:`draws`): a Future of what ``draw`` returns."""
    return run(compute.view_data, name, snap, then=lambda data: draw(name, snap, data),
               executor=draws())


def warm() -> list[Future]:
    """Start the compute processes and compute the default views and the presets' rail
    radiation in each (the first session then finds them ready): one Future per
    process (of its pid; none with 0 compute processes). :func:`wait_warm` waits."""
    pool = processes()
    if pool is None:
        return []
    from .state import AppState

    key = compute.track_key(AppState().key)
    out = []
    for w in pool.workers:
        with pool.lock:
            w.keys[key] = True
        out.append(w.pool.submit(_warm_job, compute.VIEWS))
    return out


def wait_warm(futures: list[Future], timeout: float = 300.0) -> list[int]:
    """Pids of the compute processes warmed by :func:`warm`'s ``futures``."""
    pids = []
    for f in futures:
        try:
            pids.append(f.result(timeout=timeout))
        except Exception:  # a warm-up that fails leaves the work to the first session
            pass
    return sorted(set(pids))


def worker_pids() -> list[int]:
    """Pids of the running compute processes of this process."""
    with _LOCK:
        pool = _PROCS if _PROCS is not None and _PROCS.pid == os.getpid() else None
    pids = []
    for w in (pool.workers if pool is not None else []):
        pids += [p.pid for p in list((getattr(w.pool, "_processes", None) or {}).values())
                 if p.is_alive()]
    return sorted(pids)


def shutdown() -> None:
    """End the compute processes and threads of this process (tests, server exit)."""
    global _PROCS, _THREADS, _DRAWS
    with _LOCK:
        pool = _PROCS if _PROCS is not None and _PROCS.pid == os.getpid() else None
        _PROCS = None
        th, _THREADS = _THREADS, None
        dr, _DRAWS = _DRAWS, None
    if pool is not None:
        pool.shutdown(wait=True)
    for ex in (th, dr):
        if ex is not None:
            ex.shutdown(wait=False, cancel_futures=True)
