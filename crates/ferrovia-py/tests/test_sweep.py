"""`ferrovia.sweep` on a Dask LocalCluster of 2 worker processes: every
case's summary equals the CLI's serial run of that case, a failing case is
a row with its error and does not stop the others, and the cases of a
killed worker are rerun."""

import json
import os
import signal
import time

import numpy as np
import pandas
import pytest
from dask.distributed import Client, LocalCluster

import ferrovia
from conftest import REPO, cli

WAGON = str(REPO / "models/two-axle-wagon.yaml")
# Even track (no unevenness to sample: a debug build samples it slowly).
T_END = 0.2
EVEN = {"unevenness_scale": 0.0}
GRID = {"v0": [15.0, 25.0], "Ft_max": [20000.0, 40000.0]}


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def serial(params, tmp_path, t_end=T_END):
    """The CLI's run of one case: summary.json's scalar fields."""
    out = tmp_path / "-".join(f"{k}{v}" for k, v in params.items())
    args = ["simulate", WAGON, "--t-end", str(t_end), "--no-plots", "--out", str(out)]
    for k, v in params.items():
        args += ["--set", f"{k}={v!r}"]
    cli(*args)
    return ferrovia._sweep.scalars(json.loads((out / "summary.json").read_text()))


def assert_rows_equal(row, expected):
    for k, v in expected.items():
        if isinstance(v, float) and np.isnan(v):
            assert np.isnan(row[k]), k
        else:
            assert row[k] == v, (k, row[k], v)


def test_the_grid_is_the_cartesian_product():
    assert ferrovia._sweep.cases({"a": [1, 2], "b": [3, 4, 5]}) == [
        {"a": a, "b": b} for a in (1.0, 2.0) for b in (3.0, 4.0, 5.0)
    ]
    frame = pandas.DataFrame({"a": [1.0, 2.0], "b": [7.0, 8.0]})
    assert ferrovia._sweep.cases(frame) == [{"a": 1.0, "b": 7.0}, {"a": 2.0, "b": 8.0}]


def test_every_case_equals_the_serial_run_and_a_failing_case_is_reported(client, tmp_path):
    grid = pandas.DataFrame(
        [
            {"v0": v, "Ft_max": f, "m_s": 22000.0, **EVEN}
            for v in GRID["v0"]
            for f in GRID["Ft_max"]
        ]
    )
    # A negative superstructure mass makes the model invalid, in the middle.
    grid = pandas.concat(
        [grid.iloc[:2], pandas.DataFrame([{"v0": 20.0, "Ft_max": 1.0, "m_s": -1.0, **EVEN}]), grid.iloc[2:]],
        ignore_index=True,
    )
    table = ferrovia.sweep(WAGON, grid, client=client, t_end=T_END)
    assert len(table) == 5
    assert list(table.columns[:3]) == ["v0", "Ft_max", "m_s"] and "error" in table.columns
    for i, params in enumerate(ferrovia._sweep.cases(grid)):
        row = table.iloc[i]
        assert row["v0"] == params["v0"] and row["m_s"] == params["m_s"]
        if i == 2:
            assert row["error"].startswith("ModelError") and "mass" in row["error"], row["error"]
            continue
        assert row["error"] == "", row["error"]
        assert row["initial_speed_m_s"] == params["v0"]
        assert_rows_equal(row, serial(params, tmp_path))


def held_case(model, case, overrides, gate):
    """`run_case` behind a gate: the task says which worker process runs
    it, then waits for the test to open the gate, so that the kill lands
    mid-task however fast the case itself is."""
    import pathlib

    gate = pathlib.Path(gate)
    (gate / f"started-{os.getpid()}").touch()
    while not (gate / "go").exists():
        time.sleep(0.02)
    return ferrovia._sweep.run_case(model, case, None, overrides)


def test_a_killed_workers_cases_are_rerun(client, tmp_path):
    pids = client.run(os.getpid)
    cases = ferrovia._sweep.cases({"v0": [10.0, 12.0, 14.0, 16.0, 18.0, 20.0], **EVEN})
    gate = tmp_path / "gate"
    gate.mkdir()
    futures = [
        client.submit(held_case, WAGON, c, {"t_end": 2.0}, str(gate), pure=False)
        for c in cases
    ]
    # Kill a worker process that is inside a task, then open the gate.
    deadline = time.monotonic() + 120
    started = []
    while not started and time.monotonic() < deadline:
        started = sorted(gate.glob("started-*"))
        time.sleep(0.05)
    assert started, "no task started within 120 s"
    victim_pid = int(started[0].name.split("-")[1])
    victim = next(w for w, pid in pids.items() if pid == victim_pid)
    assert not any(f.done() for f in futures)
    os.kill(victim_pid, signal.SIGKILL)
    (gate / "go").touch()
    rows = client.gather(futures)
    # The scheduler counts, per task, the workers that died running it.
    suspicious = client.run_on_scheduler(
        lambda dask_scheduler: [ts.suspicious for ts in dask_scheduler.tasks.values()]
    )
    assert max(suspicious) >= 1
    assert [r["v0"] for r in rows] == [c["v0"] for c in cases]
    assert all(r["error"] == "" for r in rows), [r["error"] for r in rows]
    # The worker was gone: its tasks ran again elsewhere and agree with the CLI.
    assert victim not in client.run(os.getpid) or client.run(os.getpid)[victim] != pids[victim]
    for r, c in zip(rows[:2], cases[:2]):
        assert_rows_equal(r, serial(c, tmp_path, t_end=2.0))
