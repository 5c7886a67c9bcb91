"""Issue 13 item 2 as Python objects: compute processes (app.jobs) and the busy state.

The solver stages run in compute processes: their results must equal the server
process's own (same code, same inputs), follow a cache clear of the server, keep
the server's file mode and see the session's uploads; a dead process fails its
job with a message and the next job runs. The busy spinner carries no label (it
showed "computing" beside "updated") and the busy state ends with the compute.
"""

import os
import signal
import time
from concurrent.futures import Future

import numpy as np
import pytest

pytest.importorskip("panel")

from railmodel import files  # noqa: E402
from railmodel.app import compute, inputs, jobs  # noqa: E402
from railmodel.app.main import Dashboard  # noqa: E402
from railmodel.app.state import AppState  # noqa: E402

#: results of the same code on the same inputs in another process of the same
#: machine: equal to the last bit (single-threaded BLAS in both)
SAME_PROCESS_RTOL = 0.0


@pytest.fixture(scope="module")
def procs():
    """Two compute processes started in server file mode (as ``railmodel serve`` does)."""
    old = os.environ.get(jobs.ENV_PROCS)
    os.environ[jobs.ENV_PROCS] = "2"
    jobs.shutdown()
    with files.serving():
        pool = jobs.processes()
    assert pool is not None
    yield pool
    jobs.shutdown()
    if old is None:
        os.environ.pop(jobs.ENV_PROCS, None)
    else:
        os.environ[jobs.ENV_PROCS] = old


def _snap(preset="thesis-soft"):
    st = AppState()
    st.load_preset(preset)
    return Dashboard(state=st)._snapshot()


def test_view_data_from_a_compute_process_equals_the_servers_own(procs):
    snap = _snap()
    for name in ("Mobility", "Decay"):
        there = jobs.call(compute.view_data, name, snap).result(timeout=300)
        here = compute.view_data(name, snap)
        if name == "Mobility":
            for m in compute.MOBILITIES:
                np.testing.assert_allclose(there["res"][m]["total"], here["res"][m]["total"],
                                           rtol=SAME_PROCESS_RTOL, atol=0)
        else:
            for d in ("vertical", "lateral"):
                a, b = there["tdr"][d], here["tdr"][d]
                assert set(a) == set(b)
                for k in a:
                    if isinstance(a[k], np.ndarray) and a[k].dtype.kind in "fc":
                        np.testing.assert_allclose(a[k], b[k], rtol=SAME_PROCESS_RTOL, atol=0)


def test_a_view_drawn_from_process_results_is_the_view_drawn_here(procs):
    snap = _snap()
    obj, texts = jobs.view("Dispersion", snap, Dashboard._view).result(timeout=300)
    ref, _ = Dashboard._build("Dispersion", snap)
    assert Dashboard._signature(obj) == Dashboard._signature(ref)
    for a, b in zip(obj.traverse(lambda e: e, ["Curve"]), ref.traverse(lambda e: e, ["Curve"])):
        np.testing.assert_allclose(a.dimension_values(1), b.dimension_values(1),
                                   rtol=SAME_PROCESS_RTOL, atol=0)


def test_compute_processes_follow_a_cache_clear_of_the_server(procs):
    snap = _snap()
    jobs.call(compute.view_data, "Dispersion", snap).result(timeout=300)
    # the job goes where the track was computed (cache affinity): its caches hold it
    assert jobs.call(compute.cache_sizes, snap["key"]).result(timeout=60)["waves"] >= 1
    compute.clear()
    sizes = jobs.call(compute.cache_sizes, snap["key"]).result(timeout=60)
    assert sum(sizes.values()) == 0, sizes


def test_compute_processes_keep_the_servers_file_mode(procs):
    assert jobs.call(files.server_mode).result(timeout=60) is True


def test_a_sessions_upload_reaches_the_compute_process(procs):
    data = b"frequency_hz,level_db\n100,1.5\n"
    token = inputs.register_upload(data, "my rough.csv", "noise.rail_roughness")
    out = jobs.call(inputs.solver_config, {"noise.rail_roughness": token}).result(timeout=60)
    path = out["noise.rail_roughness"]
    assert path != token and open(path, "rb").read() == data


def test_compute_processes_run_below_the_server_and_views_draw_in_one_thread(procs):
    """Issue 16: the server's event loop goes first when the cores are busy (the compute
    processes are COMPUTE_NICE nicer), and the views are drawn in one thread (more would
    take the interpreter lock from the event loop more often, drawing no faster)."""
    mine = os.getpriority(os.PRIO_PROCESS, 0)
    for w in procs.workers:
        nice = w.pool.submit(os.getpriority, os.PRIO_PROCESS, 0).result(timeout=120)
        assert nice == min(mine + jobs.COMPUTE_NICE, 19)
    assert jobs.draws()._max_workers == 1
    names = []
    fut = jobs.view("Dispersion", _snap(), lambda *a: names.append(
        __import__("threading").current_thread().name))
    fut.result(timeout=300)
    assert names and names[0].startswith("railmodel-draw")


def test_a_killed_compute_process_fails_its_job_with_a_message_and_the_next_runs(procs):
    snap = _snap()
    for w in procs.workers:  # a pool starts its process with its first job
        w.pool.submit(os.getpid).result(timeout=120)
    before = jobs.worker_pids()
    assert len(before) == 2
    fut = jobs.call(time.sleep, 30)
    time.sleep(1.0)
    busy = [w for w in jobs.processes().workers if w.busy]
    victim = list(busy[0].pool._processes)[0]
    os.kill(victim, signal.SIGKILL)
    chained = Future()
    jobs._chain(fut, chained)
    with pytest.raises(RuntimeError, match="compute process ended"):
        chained.result(timeout=60)
    data = jobs.call(compute.view_data, "Mobility", snap).result(timeout=300)
    assert set(data["res"]) == set(compute.MOBILITIES)
    assert victim not in jobs.worker_pids() and len(jobs.worker_pids()) == 2


# --- busy state ----------------------------------------------------------------------

def _doc_dashboard():
    from bokeh.document import Document
    import panel as pn

    doc = Document()
    pn.state.curdoc = doc
    d = Dashboard()
    root = d.__panel__().get_root(doc)
    doc.add_root(root)
    return doc, d


def _busy_text(d) -> str:
    """What the spinner's models show (their HTML text)."""
    return " ".join(str(m.text) for m, _ in d.busy._models.values())


def test_busy_spinner_has_no_label_and_the_busy_state_ends_with_the_compute():
    import panel as pn

    doc, d = _doc_dashboard()
    try:
        assert "computing" not in _busy_text(d)
        snap = d._snapshot()
        job = {"name": "Dispersion", "t0": time.perf_counter(), "doc": doc}
        d._pending = job
        d._mark_busy(job)
        assert d.computing and d.busy.value and "computing" in d.status.object
        fut = Future()
        # what the drawing thread returns (Dashboard._draw: view, texts, update plan)
        fut.set_result(d._draw("Dispersion", snap, compute.view_data("Dispersion", snap)))
        d._done(job, fut)
        assert not d.computing and not d.busy.value
        assert "updated" in d.status.object and "computing" not in d.status.object
        assert "computing" not in _busy_text(d)
    finally:
        pn.state.curdoc = None


def test_a_tab_changed_during_a_compute_does_not_keep_a_computing_status():
    import panel as pn

    doc, d = _doc_dashboard()
    try:
        d.start()  # headless document: the Dispersion view drawn here
        job = {"name": "Mobility", "t0": time.perf_counter(), "doc": doc}
        d._pending = job
        d._mark_busy(job)
        d._stale.discard("Dispersion")
        d.tabs.active = 0  # back to Dispersion (drawn, up to date) while Mobility computes
        fut = Future()
        snap = d._snapshot()
        fut.set_result(d._draw("Mobility", snap, compute.view_data("Mobility", snap)))
        d._done(job, fut)
        assert not d.busy.value and "computing" not in d.status.object
        assert "Dispersion" in d.status.object
    finally:
        pn.state.curdoc = None


def test_zip_export_reports_progress_to_the_end_from_a_thread(monkeypatch):
    """The zip is made in a thread with progress: every part counted once, in order, to
    done == total (plots faked here: their rendering is tested with chromium elsewhere)."""
    import io
    import zipfile

    from railmodel.app import export

    monkeypatch.setattr(export, "png_bytes", lambda obj: b"\x89PNG fake")
    monkeypatch.setattr(export, "svg_text", lambda obj: "<svg/>")
    d = Dashboard()
    seen = []
    snap = d._snapshot(phase=0.0)
    fut = jobs.threads().submit(Dashboard._zip_files, snap, d.state.shape_frequency,
                                d.state.to_json(), d._zip_meta(), lambda *a: seen.append(a))
    z = zipfile.ZipFile(io.BytesIO(fut.result(timeout=600)))
    done = [s[0] for s in seen]
    total = seen[0][1]
    assert done == list(range(total + 1))
    assert {s[1] for s in seen} == {total}
    assert {"dispersion.csv", "configuration.json", "dispersion.png", "decay.svg"} <= \
        set(z.namelist())
    d._zip_progress(*seen[-1])
    assert not d.zip_progress.visible and "ready" in d.zip_status.object
    d._zip_progress(*seen[1])
    assert d.zip_progress.visible and d.zip_progress.value == 1


@pytest.mark.parametrize("raw", ["two", "-1", "17"])
def test_a_wrong_compute_process_setting_is_one_error_naming_it(monkeypatch, raw):
    from railmodel.errors import InputError

    monkeypatch.setenv(jobs.ENV_PROCS, raw)
    with pytest.raises(InputError, match=jobs.ENV_PROCS):
        jobs.procs_wanted()


def test_compute_process_ends_when_its_server_is_killed(tmp_path):
    """A server killed without closing its pool (SIGKILL, or SIGTERM then kill) must not leave
    its compute processes behind: they computed for nobody and held the server's stdout pipe
    open (a test reading the server's output waited for ever)."""
    import subprocess
    import sys

    script = (
        "import os, sys\n"
        "from railmodel.app import jobs\n"
        "w = jobs._Worker()\n"
        "print(w.pool.submit(os.getpid).result(timeout=120), flush=True)\n"
        "os._exit(0)\n")  # no pool shutdown: as a killed server
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=180)
    child = int(out.stdout.split()[-1])
    deadline = time.time() + 10.0  # the watch polls once a second
    while time.time() < deadline:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        time.sleep(0.2)
    os.kill(child, signal.SIGKILL)
    raise AssertionError(f"compute process {child} outlived its server")
