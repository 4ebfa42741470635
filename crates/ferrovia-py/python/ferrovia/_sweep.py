"""Parameter sweeps on a Dask distributed cluster: one task per case.

The scheduling, retries and the rerun of a dead worker's tasks are Dask's
(`dask.distributed`); this module only turns a grid into cases, runs one
case (`Model.simulate` with the case's parameters) and gathers the rows.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ._native import Model

#: Summary fields that are not results of the case (they vary run to run).
TIMING_FIELDS = ("wall_time_s", "realtime_factor", "compile_time_s")


def cases(grid: Any) -> list[dict[str, float]]:
    """The cases of `grid`: a dict of parameter name to values (their
    cartesian product, the first name varying slowest), or a pandas
    DataFrame with one case per row and one column per parameter."""
    if hasattr(grid, "to_dict") and hasattr(grid, "columns"):
        return [{str(k): float(v) for k, v in row.items()} for row in grid.to_dict("records")]
    if not isinstance(grid, Mapping):
        raise TypeError("grid: a dict of parameter name to a list of values, or a DataFrame")
    names = list(grid)
    values = []
    for name in names:
        v = grid[name]
        v = [v] if isinstance(v, (int, float)) else list(v)
        if not v:
            raise ValueError(f"grid[{name!r}] has no values")
        values.append([float(x) for x in v])
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def scalars(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The summary's scalar fields (numbers, booleans) and the end reason
    and time, as one table row; timings are left out."""
    row: dict[str, Any] = {
        "end_reason": summary["end"]["reason"],
        "end_t": summary["end"]["t"],
    }
    for k, v in summary.items():
        if k not in TIMING_FIELDS and (v is None or isinstance(v, (bool, int, float))):
            row[k] = math.nan if v is None else v
    return row


@functools.lru_cache(maxsize=8)
def _model(path: str) -> Model:
    # One load per worker process and model; each case's parameters are
    # given to `simulate` (which compiles the scenario with them).
    return Model.load(path)


def run_case(
    model_path: str, params: Mapping[str, float], scenario: str | None, options: Mapping[str, Any]
) -> dict[str, Any]:
    """One case: its parameters, the summary's scalars and `error` (empty
    when it ran). A case that fails is a row with its error, not an
    exception, so that it does not stop the others."""
    row: dict[str, Any] = dict(params)
    try:
        model = _model(model_path)
        result = model.simulate(scenario=scenario, set=dict(params), progress=False, **options)
        row.update(scalars(result.summary))
        row["error"] = ""
    except Exception as e:  # noqa: BLE001 - every failure of a case is reported in its row
        row["error"] = f"{type(e).__name__}: {e}"
    return row


def sweep(
    model_path: str | os.PathLike[str],
    grid: Any,
    scenario: str | None = None,
    client: Any = None,
    *,
    t_end: float | None = None,
    dt: float | None = None,
    integrator: str | None = None,
    out: str | os.PathLike[str] | None = None,
    retries: int = 1,
) -> Any:
    """Runs every case of `grid` (see :func:`cases`) on a Dask cluster and
    returns a pandas DataFrame, one row per case in the grid's order: its
    parameters, the summary's scalar fields (``stop_distance_m``, ...) and
    ``error`` (empty where the case ran).

    `client` is a ``dask.distributed.Client`` (for example on a
    ``dask_jobqueue.SLURMCluster``); without one a LocalCluster of one
    single-threaded worker process per core runs here and is closed after.
    `out` keeps each case's outputs in ``out/case-<i>``. A task whose worker
    dies is rerun by the scheduler; `retries` reruns a task that raised.
    """
    import pandas
    from dask.distributed import Client, LocalCluster

    path = str(Path(model_path).resolve())
    all_cases = cases(grid)
    options: dict[str, Any] = {"t_end": t_end, "dt": dt, "integrator": integrator}
    options = {k: v for k, v in options.items() if v is not None}
    own = client is None
    if own:
        cluster = LocalCluster(
            n_workers=os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    try:
        futures = []
        for i, params in enumerate(all_cases):
            opts = dict(options)
            if out is not None:
                opts["out"] = str(Path(out).resolve() / f"case-{i}")
            futures.append(
                client.submit(
                    run_case,
                    path,
                    params,
                    scenario,
                    opts,
                    key=f"ferrovia-case-{i}-{os.urandom(4).hex()}",
                    retries=retries,
                    pure=False,
                )
            )
        rows = client.gather(futures)
    finally:
        if own:
            client.close()
            cluster.close()
    return pandas.DataFrame(rows)


__all__: Sequence[str] = ["cases", "run_case", "scalars", "sweep"]
