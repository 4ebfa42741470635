"""A run from Python equals the CLI's `simulate`: the same channels under the
CSV's names, every value equal to the CSV's to its precision (11
significant digits: the package keeps full precision), the same summary;
Ctrl-C stops a run cleanly."""

import _thread
import csv
import json
import threading
import time

import numpy as np
import pytest

import ferrovia
from conftest import REPO, cli

WAGON = REPO / "models/two-axle-wagon.yaml"
T_END = "0.05"


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    cli("simulate", str(WAGON), "--t-end", T_END, "--no-plots", "--out", str(base / "cli"))
    model = ferrovia.Model.load(WAGON)
    result = model.simulate(t_end=float(T_END), out=base / "py", progress=False)
    return base, result


def test_channels_equal_the_cli_csv(runs):
    base, result = runs
    names, values = read_csv(base / "cli" / "timeseries.csv")
    assert list(result.channels) == names
    assert values.shape[0] == 11  # t = 0, 0.005, ..., 0.05
    for j, name in enumerate(names):
        mine = result.channels[name]
        assert mine.dtype == np.float64 and mine.shape == (values.shape[0],)
        # The CSV writes every number in its shortest round-trip form, so
        # the in-memory series and the CSV's are the same f64s.
        np.testing.assert_array_equal(mine, values[:, j], err_msg=name)
    # The package's own CSV is the CLI's, byte for byte.
    assert (base / "py" / "timeseries.csv").read_bytes() == (
        base / "cli" / "timeseries.csv"
    ).read_bytes()


def test_summary_equals_the_cli_summary(runs):
    base, result = runs
    theirs = json.loads((base / "cli" / "summary.json").read_text())
    ours = result.summary
    assert ours == json.loads((base / "py" / "summary.json").read_text())
    timing = {"wall_time_s", "realtime_factor", "compile_time_s", "outputs"}
    assert {k: v for k, v in ours.items() if k not in timing} == {
        k: v for k, v in theirs.items() if k not in timing
    }
    assert ours["end"]["reason"] == "end_time"
    assert result.out == base / "py" or str(result.out) == str(base / "py")


def test_to_pandas(runs):
    pandas = pytest.importorskip("pandas")
    _, result = runs
    df = result.to_pandas()
    assert isinstance(df, pandas.DataFrame)
    assert list(df.columns) == list(result.channels)
    np.testing.assert_array_equal(df["x'"].to_numpy(), result.channels["x'"])


def test_without_out_no_folder_is_kept():
    model = ferrovia.Model.load(WAGON)
    result = model.simulate(t_end=0.01, progress=False, set={"unevenness_scale": 0.0})
    assert result.out is None
    assert result.channels["t"][-1] == pytest.approx(0.01)
    assert result.summary["end"]["reason"] == "end_time"


def test_bad_arguments_are_refused():
    model = ferrovia.Model.load(WAGON)
    with pytest.raises(ValueError, match="integrator `euler`"):
        model.simulate(integrator="euler")
    with pytest.raises(ValueError, match="t_end must be a positive"):
        model.simulate(t_end=-1.0)
    with pytest.raises(ferrovia.ModelError):
        model.simulate(scenario="no-such-scenario")


def test_ctrl_c_stops_the_run_cleanly(tmp_path):
    """SIGINT (as Ctrl-C delivers it) during a long run: the run stops at its
    next step, writes its CSV and summary, and KeyboardInterrupt is raised."""
    model = ferrovia.Model.load(WAGON)
    out = tmp_path / "run"
    sent = []

    def interrupt_once_running():
        # The CSV exists once the run's set-up (unevenness sampling) is done.
        deadline = time.monotonic() + 120
        while not (out / "timeseries.csv").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)
        sent.append(time.monotonic())
        _thread.interrupt_main()  # what the SIGINT handler does

    threading.Thread(target=interrupt_once_running, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        model.simulate(t_end=100.0, out=out, progress=False)
    assert sent and time.monotonic() - sent[0] < 30
    summary = json.loads((out / "summary.json").read_text())
    assert summary["end"]["reason"] == "interrupted"
    assert summary["end"]["t"] < 100.0
    names, values = read_csv(out / "timeseries.csv")
    assert names[0] == "t" and values.shape[1] == len(names)
    assert not (out / ".ferrovia.lock").exists()
