"""Shared helpers: the repository root and the `ferrovia` command line.

The tests compare the package with the CLI built from the same sources
(`cargo build --bin ferrovia`, or any `cargo test --workspace`): set
FERROVIA_CLI to use another binary.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


def cli_path() -> Path:
    given = os.environ.get("FERROVIA_CLI")
    path = Path(given).resolve() if given else REPO / "target" / "debug" / "ferrovia"
    if not path.is_file():
        pytest.fail(
            f"the ferrovia CLI is not at {path}: build it with `cargo build --bin ferrovia` "
            "(or set FERROVIA_CLI); these tests compare the package with it"
        )
    return path


def cli(*args: str) -> str:
    """Runs the CLI from the repository root and returns its stdout."""
    done = subprocess.run(
        [str(cli_path()), *args], cwd=REPO, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise AssertionError(f"ferrovia {' '.join(args)} failed:\n{done.stderr}")
    return done.stdout


def cli_json(*args: str) -> dict:
    return json.loads(cli(*args))
