"""Per-call overhead of `Model.assemble` from Python on the two-axle wagon.

Run on a quiet machine with a release build of the package
(`pip install ./crates/ferrovia-py`):

    python crates/ferrovia-py/bench/assemble_overhead.py

It times, at the wagon's reference state S1 (`zeta_amp = 0.002`, case a of
BENCHMARKS.md):

- one `assemble(t, q, qd)` call from Python (M and F returned as new numpy
  arrays), the best of several repeats of many calls;
- the same evaluation per state inside one batched call of K states, where
  the Python-side cost is paid once (GIL released, M and F copied into the
  batch's arrays): this is the Rust call plus the copy of M and F;
- and prints the overhead: one call minus the batched per-state time.

The Rust call alone is case a's `evaluate` row of BENCHMARKS.md (criterion,
`cargo xtask bench`), which the overhead is compared with. Target: under
2 us of overhead per call for the dense wagon.
"""

import json
import os
import sys
import timeit
from pathlib import Path

import numpy as np

import ferrovia

REPO = Path(__file__).resolve().parents[3]
# Counts can be lowered (CALLS=100 K=100) to check that the script runs.
CALLS = int(os.environ.get("CALLS", 200_000))
REPEATS = 7
K = int(os.environ.get("K", 100_000))


def best(stmt, number, repeat=REPEATS):
    return min(timeit.repeat(stmt, number=number, repeat=repeat)) / number


def main() -> None:
    model = ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml", set={"zeta_amp": 0.002})
    s1 = json.loads((REPO / "models/states/wagon-S1.json").read_text())
    t = float(s1.get("t", 0.0))
    q = np.array(s1["q"], dtype=np.float64)
    qd = np.array(s1["qd"], dtype=np.float64)

    single = best(lambda: model.assemble(t, q, qd), CALLS)
    single_acc = best(lambda: model.accelerations(t, q, qd), CALLS)
    qs, qds = np.tile(q, (K, 1)), np.tile(qd, (K, 1))
    batched = best(lambda: model.assemble(t, qs, qds), 1) / K
    batched_acc = best(lambda: model.accelerations(t, qs, qds), 1) / K

    us = 1e6
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, ferrovia {ferrovia.__version__}")
    print(f"assemble, one call:           {single * us:8.3f} us")
    print(f"assemble, per state of {K}: {batched * us:8.3f} us")
    print(f"assemble overhead per call:   {(single - batched) * us:8.3f} us (target < 2 us)")
    print(f"accelerations, one call:      {single_acc * us:8.3f} us")
    print(f"accelerations, per state:     {batched_acc * us:8.3f} us")
    print(f"accelerations overhead:       {(single_acc - batched_acc) * us:8.3f} us")


if __name__ == "__main__":
    main()
