"""A URDF robot from Python against Pinocchio 4.1.0 (tests/urdf/fixtures:
M = crba, F = -nonLinearEffects at seeded random states). Robots without
joint friction or mimic joints; joint damping d adds -d q' to Pinocchio's F
(the URDF `<dynamics damping>` law, README "URDF")."""

import json

import numpy as np
import pytest

import ferrovia
from conftest import REPO

ROBOTS = ["ur5_robot", "kinova", "double_pendulum_simple", "double_pendulum_continuous"]


def fixture(robot):
    name = "ur5" if robot == "ur5_robot" else robot
    fx = json.loads((REPO / "tests/urdf/fixtures" / f"{name}.json").read_text())
    assert not fx["mimic"]
    assert not any(fx["joint_friction"].values())
    return fx


@pytest.mark.parametrize("robot", ROBOTS)
def test_mass_matrix_and_forces_match_pinocchio(robot):
    fx = fixture(robot)
    model = ferrovia.Model.load(REPO / "tests/urdf" / f"{robot}.urdf")
    ours = model.coordinates
    theirs = fx["coordinates"]
    assert sorted(ours) == sorted(theirs)
    perm = [theirs.index(c) for c in ours]  # ours[i] is theirs[perm[i]]
    assert len(fx["samples"]) >= 3
    for s in fx["samples"]:
        q = np.array(s["q"])[perm]
        qd = np.array(s["qd"])[perm]
        M_ref = np.array(s["mass_matrix"])[np.ix_(perm, perm)]
        damping = np.array([fx["joint_damping"].get(c, 0.0) for c in ours])
        F_ref = np.array(s["F"])[perm] - damping * qd
        M, F = model.assemble(0.0, q, qd)
        scale_m = np.abs(M_ref).max()
        scale_f = max(np.abs(F_ref).max(), 1.0)
        np.testing.assert_allclose(M, M_ref, rtol=0, atol=1e-12 * scale_m)
        np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-12 * scale_f)
