"""The README's Python example runs as written (from the repository root)
and does what its comments say."""

import re

import numpy as np

from conftest import REPO


def readme_example() -> str:
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    # The first example; the second needs a Slurm cluster (dask-jobqueue).
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 2 and "SLURMCluster" in blocks[1]
    return blocks[0]


def test_the_readme_example_runs(monkeypatch, capsys):
    code = readme_example()
    assert len(code.strip().splitlines()) <= 12
    monkeypatch.chdir(REPO)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    M, F, qdd = scope["M"], scope["F"], scope["qdd"]
    n = scope["model"].n
    assert M.shape == (n, n) and F.shape == (n,)
    np.testing.assert_allclose(M @ qdd, F, atol=1e-9 * np.abs(F).max())
    assert scope["N"] > 0  # the wheel presses on the rail at rest
    run = scope["run"]
    assert run.summary["end"]["reason"] == "end_time"
    np.testing.assert_array_equal(scope["speed"], run.channels["x'"])
    assert capsys.readouterr().out.startswith("end_time ")
