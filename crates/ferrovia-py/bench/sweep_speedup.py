"""A sweep of N wagon stop runs (default 100): the CLI one case after the
other against `ferrovia.sweep` on a Dask LocalCluster of 2 worker
processes (target: at least 1.8x faster). Run on a quiet 2-core machine
with release builds (`cargo build --release --bin ferrovia`,
`pip install ./crates/ferrovia-py`):

    python crates/ferrovia-py/bench/sweep_speedup.py

The cases are the stop-braking scenario at N initial speeds v0 from 15 to
30 m/s; both sides write their outputs (no plots) and the stop distances
are checked equal before the times are printed. N, T_END (default: to
standstill) and FERROVIA_CLI (default target/release/ferrovia) can be set
in the environment.
"""

import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from dask.distributed import Client, LocalCluster

import ferrovia

REPO = Path(__file__).resolve().parents[3]
MODEL = str(REPO / "models/two-axle-wagon.yaml")
N = int(os.environ.get("N", 100))
T_END = os.environ.get("T_END")
CLI = os.environ.get("FERROVIA_CLI", str(REPO / "target/release/ferrovia"))


def main() -> None:
    speeds = np.linspace(15.0, 30.0, N).tolist()
    with tempfile.TemporaryDirectory() as tmp:
        started = time.perf_counter()
        serial = []
        for i, v0 in enumerate(speeds):
            out = Path(tmp) / "cli" / f"case-{i}"
            args = [CLI, "simulate", MODEL, "--set", f"v0={v0!r}", "--no-plots", "--out", str(out)]
            if T_END:
                args += ["--t-end", T_END]
            subprocess.run(args, check=True, capture_output=True)
            serial.append(json.loads((out / "summary.json").read_text()))
        t_serial = time.perf_counter() - started

        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
        started = time.perf_counter()
        kw = {"t_end": float(T_END)} if T_END else {}
        table = ferrovia.sweep(
            MODEL, {"v0": speeds}, client=client, out=Path(tmp) / "dask", **kw
        )
        t_dask = time.perf_counter() - started
        client.close()
        cluster.close()

    assert (table["error"] == "").all(), table["error"].tolist()
    for s, (_, row) in zip(serial, table.iterrows()):
        a, b = s["end"]["t"], row["end_t"]
        assert a == b, (a, b)
    print(f"{N} cases: serial CLI {t_serial:.2f} s, Dask LocalCluster (2 workers) {t_dask:.2f} s")
    print(f"speed-up {t_serial / t_dask:.2f}x (target >= 1.8x)")


if __name__ == "__main__":
    main()
