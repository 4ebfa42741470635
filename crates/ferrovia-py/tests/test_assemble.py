"""M and F from Python equal the CLI's `assemble --format json` bit for bit.

Both are the same Rust evaluation; what is checked here is the binding:
the state passed in, the layout of M (row i, column j), the sparse pattern
(scipy CSR against the CLI's entries), the batched form, and that the
returned numbers are not rounded anywhere (JSON prints the shortest
representation that reads back exactly, so equality is bit for bit).
"""

import json

import numpy as np
import pytest

import ferrovia
from conftest import REPO, cli_json

# (model, state file or None, --set overrides)
CASES = [
    ("models/two-axle-wagon.yaml", "models/states/wagon-S0.json", {}),
    ("models/two-axle-wagon.yaml", "models/states/wagon-S1.json", {"zeta_amp": 0.002}),
    ("models/freight-train.yaml", None, {"n_wagons": 3}),
    ("models/wheelset-s1002.yaml", None, {}),
    (
        "models/trailer-car.yaml",
        "models/states/trailer-car-S1.json",
        {"harm_zv": 2e-5, "harm_ya": 1e-4, "harm_cl": 2e-5},
    ),
]


def state(model: ferrovia.Model, state_file):
    """The state file's (t, q, qd), or a generic state off rest for models without one."""
    n = model.n
    if state_file is not None:
        s = json.loads((REPO / state_file).read_text())
        q = np.array(s.get("q", [0.0] * n), dtype=float)
        return float(s.get("t", 0.0)), q, np.array(s.get("qd", [0.0] * n), dtype=float)
    rng = np.random.default_rng(19)
    return 0.3, 1e-3 * rng.standard_normal(n), 1e-2 * rng.standard_normal(n)


def cli_args(path, t, q, qd, overrides):
    def values(v):
        return ",".join(repr(float(x)) for x in v)

    args = ["assemble", path, "--t", repr(float(t)), "--q", values(q), "--qd", values(qd)]
    for k, v in overrides.items():
        args += ["--set", f"{k}={v!r}"]
    return args


@pytest.mark.parametrize("path,state_file,overrides", CASES, ids=lambda c: str(c))
def test_dense_matches_the_cli_bit_for_bit(path, state_file, overrides):
    model = ferrovia.Model.load(REPO / path, set=overrides)
    t, q, qd = state(model, state_file)
    ref = cli_json(*cli_args(path, t, q, qd, overrides))
    assert model.coordinates == ref["coordinates"]
    M, F = model.assemble(t, q, qd)
    assert M.shape == (model.n, model.n) and M.dtype == np.float64
    np.testing.assert_array_equal(M, np.array(ref["M"]))
    np.testing.assert_array_equal(F, np.array(ref["F"]))
    np.testing.assert_array_equal(model.accelerations(t, q, qd), np.array(ref["qdd"]))
    assert model.outputs(t, q, qd) == ref["forces"]


@pytest.mark.parametrize("path,state_file,overrides", CASES, ids=lambda c: str(c))
def test_sparse_matches_the_cli_bit_for_bit(path, state_file, overrides):
    model = ferrovia.Model.load(REPO / path, set=overrides)
    t, q, qd = state(model, state_file)
    ref = cli_json(*cli_args(path, t, q, qd, overrides), "--sparse")
    M, F = model.assemble(t, q, qd, sparse=True)
    assert M.format == "csr" and M.shape == (model.n, model.n)
    coo = M.tocoo()
    mine = sorted(zip(coo.row.tolist(), coo.col.tolist(), coo.data.tolist()))
    theirs = sorted((i, j, v) for i, j, v in ref["M"]["entries"])
    assert mine == theirs
    assert M.nnz == ref["nnz"]
    np.testing.assert_array_equal(F, np.array(ref["F"]))


def test_a_batch_equals_one_call_per_state():
    model = ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml", set={"zeta_amp": 0.002})
    n, k = model.n, 5
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 2.0, k)
    q = 1e-3 * rng.standard_normal((k, n))
    qd = rng.standard_normal((k, n)) + np.array([27.0] + [0.0] * (n - 1))
    Ms, Fs = model.assemble(t, q, qd)
    assert Ms.shape == (k, n, n) and Fs.shape == (k, n)
    Ss, Gs = model.assemble(t, q, qd, sparse=True)
    A = model.accelerations(t, q, qd)
    for i in range(k):
        M, F = model.assemble(t[i], q[i], qd[i])
        np.testing.assert_array_equal(Ms[i], M)
        np.testing.assert_array_equal(Fs[i], F)
        np.testing.assert_array_equal(Ss[i].toarray(), M)
        np.testing.assert_array_equal(Gs[i], F)
        # q'' solves M q'' = F (an independent dense solve, not the package's LU).
        np.testing.assert_allclose(M @ A[i], F, rtol=1e-9, atol=1e-9 * np.abs(F).max())
    # One time for every state broadcasts.
    Mt, _ = model.assemble(1.0, q, qd)
    np.testing.assert_array_equal(Mt[2], model.assemble(1.0, q[2], qd[2])[0])


def test_lists_and_other_dtypes_are_taken_and_wrong_shapes_refused():
    model = ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml")
    n = model.n
    M1, F1 = model.assemble(0, [0] * n, [0] * n)
    M2, F2 = model.assemble(0.0, np.zeros(n, dtype=np.float32), np.zeros(n))
    np.testing.assert_array_equal(M1, M2)
    np.testing.assert_array_equal(F1, F2)
    with pytest.raises(ValueError, match="expected \\(7,\\)"):
        model.assemble(0.0, np.zeros(n + 1), np.zeros(n + 1))
    with pytest.raises(ValueError, match="must match"):
        model.assemble(0.0, np.zeros(n), np.zeros((2, n)))
    with pytest.raises(ValueError, match="t has 3 values"):
        model.assemble(np.zeros(3), np.zeros((2, n)), np.zeros((2, n)))


def test_names_parameters_and_elements():
    model = ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml", set={"zeta_amp": 0.002})
    assert model.coordinates == ["x", "z1", "z2", "zk1", "zk2", "phik1", "phik2"]
    assert model.parameters["zeta_amp"] == 0.002
    assert list(model.elements)[0] == "gravity"
    assert model.elements["contact1"] == ["N", "F", "mu"]


def test_linearize_matches_finite_differences_of_F():
    """K = -dF/dq at rest (q0'' = 0 there, so the d(M q0'')/dq term vanishes)."""
    model = ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml", set={"unevenness_scale": 0})
    n = model.n
    q0, qd0 = np.zeros(n), np.zeros(n)
    lin = model.linearize(0.0, q0, qd0)
    np.testing.assert_allclose(lin.qdd, model.accelerations(0.0, q0, qd0), atol=1e-12)
    M0, _ = model.assemble(0.0, q0, qd0)
    np.testing.assert_array_equal(lin.M, M0)
    h = 1e-6
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        dF = (model.assemble(0.0, q0 + e, qd0)[1] - model.assemble(0.0, q0 - e, qd0)[1]) / (2 * h)
        scale = max(np.abs(lin.K).max(), 1.0)
        np.testing.assert_allclose(lin.K[:, j], -dF, atol=1e-6 * scale)
    A = lin.A
    assert A.shape == (2 * n, 2 * n)
    np.testing.assert_array_equal(A[:n, n:], np.eye(n))
    np.testing.assert_allclose(M0 @ A[n:, :n], -lin.K, atol=1e-6 * np.abs(lin.K).max())
