"""Errors carry their locations: ferrovia.ModelError.diagnostics are the
library's own diagnostics (file, 1-based line and column, document path,
message, expected, hint), at the same places the CLI reports."""

import re
import subprocess
from pathlib import Path

import pytest

import ferrovia
from conftest import REPO, cli_path


def test_a_negative_mass_is_located_at_its_value(tmp_path):
    text = (REPO / "models/two-axle-wagon.yaml").read_text()
    lines = text.splitlines(keepends=True)
    # The first body's mass, written `mass: m_s`, becomes a negative number.
    k = next(i for i, l in enumerate(lines) if l.strip() == "mass: m_s")
    lines[k] = lines[k].replace("m_s", "-3.5")
    bad = tmp_path / "wagon.yaml"
    bad.write_text("".join(lines))
    with pytest.raises(ferrovia.ModelError) as caught:
        ferrovia.Model.load(bad)
    errors = [d for d in caught.value.diagnostics if d.severity == "error"]
    assert len(errors) == 1, errors
    d = errors[0]
    assert Path(d.file).name == "wagon.yaml"
    assert (d.line, d.column) == (k + 1, lines[k].index("-3.5") + 1)
    assert d.path == "bodies[0].mass"
    assert "mass" in d.message and "-3.5" in d.message
    assert d.expected and d.hint
    # str(error) is the rendered report, pointing at the same place.
    assert f"wagon.yaml:{d.line}:{d.column}" in str(caught.value)


def test_an_unknown_parameter_in_set_is_an_error_too():
    with pytest.raises(ferrovia.ModelError) as caught:
        ferrovia.Model.load(REPO / "models/two-axle-wagon.yaml", set={"no_such_parameter": 1.0})
    assert any("no_such_parameter" in d.message for d in caught.value.diagnostics)


def bad_files():
    return sorted((REPO / "tests/bad-models").glob("*.yaml")) + sorted(
        (REPO / "tests/bad-urdf").glob("*.urdf")
    )


def test_every_bad_file_is_located_where_the_cli_says(monkeypatch):
    """Each located error the package raises is one `ferrovia validate` prints
    (`--> file:line:column`), for every bad model and robot of the repository."""
    monkeypatch.chdir(REPO)  # file names relative to the root, as the CLI's
    located = 0
    for path in bad_files():
        rel = path.relative_to(REPO)
        try:
            ferrovia.Model.load(rel)
        except ferrovia.ModelError as e:
            diags = e.diagnostics
        else:
            # `validate` also checks scenarios; loading alone may accept the file.
            continue
        assert diags, rel
        done = subprocess.run(
            [str(cli_path()), "validate", str(rel)], cwd=REPO, capture_output=True, text=True
        )
        assert done.returncode == 1, (rel, done.stderr)
        cli_locations = set(re.findall(r"--> (\S+:\d+:\d+)", done.stderr))
        for d in diags:
            if d.line is not None:
                assert f"{d.file}:{d.line}:{d.column}" in cli_locations, (rel, d)
                located += 1
    assert located >= 30


def test_a_bad_urdf_is_located(monkeypatch):
    monkeypatch.chdir(REPO)
    with pytest.raises(ferrovia.ModelError) as caught:
        ferrovia.Model.load("tests/bad-urdf/mass-negative.urdf")
    (d,) = [d for d in caught.value.diagnostics if d.severity == "error"]
    assert d.path == "robot/link[1]/inertial/mass@value"
    text = (REPO / "tests/bad-urdf/mass-negative.urdf").read_text().splitlines()
    assert text[d.line - 1][d.column - 1 :].startswith("-2.0")


def test_a_missing_file_is_a_model_error():
    with pytest.raises(ferrovia.ModelError):
        ferrovia.Model.load(REPO / "models/does-not-exist.yaml")
