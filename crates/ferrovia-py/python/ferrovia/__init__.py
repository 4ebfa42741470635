"""ferrovia: multibody dynamics of railway vehicles with declarative assembly.

Load a YAML or URDF model, evaluate its equations of motion
M(q, q', t) q'' = F(q, q', t), its element outputs and its exact
linearisation, and run its scenarios::

    import ferrovia
    model = ferrovia.Model.load("models/two-axle-wagon.yaml", set={"zeta_amp": 0.002})
    M, F = model.assemble(0.0, q, qd)
    run = model.simulate(t_end=1.0)
    run.channels["x'"]

:func:`sweep` runs the cases of a parameter grid on a Dask cluster.

A model that cannot be loaded raises :class:`ModelError`, whose
``diagnostics`` locate every problem (file, line, column, document path).
"""

from importlib.metadata import PackageNotFoundError, version

from ._native import (
    Diagnostic,
    EvaluationError,
    Linearization,
    Model,
    ModelError,
    SimulationError,
    SimulationResult,
)
from ._sweep import sweep

try:
    __version__ = version("ferrovia")
except PackageNotFoundError:  # imported from a source tree
    __version__ = "0+unknown"

__all__ = [
    "Diagnostic",
    "EvaluationError",
    "Linearization",
    "Model",
    "ModelError",
    "SimulationError",
    "SimulationResult",
    "sweep",
]
