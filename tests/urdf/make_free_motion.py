"""Reference for `ferrovia simulate ROBOT.urdf --t-end T` on a model without
scenarios (issue 21.3): the free motion of UR5 from the zero state under
gravity, from Pinocchio's ABA integrated with scipy's DOP853 at tight
tolerances. Writes tests/urdf/fixtures/ur5_free_motion.json.

    pip install pin==4.1.0 numpy scipy
    python3 tests/urdf/make_free_motion.py
"""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import scipy
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
URDF = HERE / "ur5_robot.urdf"
TIMES = [0.1, 0.2, 0.3]

model = pin.buildModelFromUrdf(str(URDF))
data = model.createData()
model.gravity.linear = np.array([0.0, 0.0, -9.81])
names = [model.names[j] for j in range(1, model.njoints)]
assert model.nq == model.nv == len(names)


def rhs(_t, x):
    q, v = x[: model.nq], x[model.nq :]
    a = pin.aba(model, data, q, v, np.zeros(model.nv))
    return np.concatenate([v, a])


sol = solve_ivp(
    rhs, (0.0, TIMES[-1]), np.zeros(2 * model.nq), method="DOP853",
    t_eval=TIMES, rtol=1e-12, atol=1e-14,
)
assert sol.success
out = {
    "robot": "ur5",
    "urdf": "tests/urdf/ur5_robot.urdf",
    "generator": {
        "script": "tests/urdf/make_free_motion.py",
        "pinocchio": pin.__version__,
        "scipy": scipy.__version__,
        "integration": "DOP853, rtol 1e-12, atol 1e-14, tau = 0",
    },
    "coordinates": names,
    "samples": [
        {"t": t, "q": sol.y[: model.nq, k].tolist(), "qd": sol.y[model.nq :, k].tolist()}
        for k, t in enumerate(TIMES)
    ],
}
(HERE / "fixtures" / "ur5_free_motion.json").write_text(json.dumps(out, indent=1) + "\n")
