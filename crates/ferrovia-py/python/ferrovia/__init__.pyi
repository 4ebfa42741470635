"""Type stubs of ferrovia (the extension module ferrovia._native)."""

from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Integrator = Literal["rk4", "dopri5", "zhai", "implicit", "implicit-sparse"]
BackendName = Literal["auto", "interpreted", "compiled"]

class Diagnostic:
    """One located problem of a model file."""

    severity: Literal["error", "warning"]
    file: str
    line: int | None
    """1-based; None when the problem is not at one place (a URDF's translation)."""
    column: int | None
    path: str
    """Document path of the offending value, e.g. ``bodies[2].inertia``."""
    message: str
    expected: str | None
    hint: str | None

class ModelError(Exception):
    """A model that cannot be loaded; ``str(e)`` is the rendered report."""

    diagnostics: list[Diagnostic]

class EvaluationError(Exception):
    """M and F cannot be evaluated, or M q'' = F solved, at a state."""

class SimulationError(Exception):
    """A run that cannot start or write its outputs."""

class Linearization:
    """M dq'' + C dq' + K dq = 0 about a state."""

    @property
    def M(self) -> FloatArray: ...
    @property
    def C(self) -> FloatArray: ...
    @property
    def K(self) -> FloatArray: ...
    @property
    def A(self) -> FloatArray:
        """[[0, I], [-M^-1 K, -M^-1 C]] over [q, q'] (2n x 2n)."""
    @property
    def qdd(self) -> FloatArray: ...
    @property
    def kinks(self) -> list[tuple[str | None, str, float]]:
        """Non-smooth operations at their switch: (element, operation, argument)."""

class SimulationResult:
    """A run's time series and summary."""

    @property
    def channels(self) -> dict[str, FloatArray]:
        """Time series under the CSV's channel names (``t``, ``x``, ``x'``, ``contact1.N``, ...)."""
    @property
    def summary(self) -> dict[str, Any]:
        """``summary.json`` as a dict (end reason, stop distance, extremes, ...)."""
    @property
    def out(self) -> Path | None:
        """The output folder when ``simulate(out=...)`` was given one."""
    def to_pandas(self) -> Any:
        """The channels as a ``pandas.DataFrame`` (needs pandas)."""

class Model:
    """A loaded model and its equations of motion M(q, q', t) q'' = F(q, q', t)."""

    @staticmethod
    def load(path: str | PathLike[str], set: Mapping[str, float] | None = None) -> Model:
        """Loads YAML, or URDF by the ``.urdf`` extension; raises ModelError."""
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Path: ...
    @property
    def n(self) -> int: ...
    @property
    def coordinates(self) -> list[str]: ...
    @property
    def parameters(self) -> dict[str, float]: ...
    @property
    def elements(self) -> dict[str, list[str]]:
        """Element name -> the quantities it reports, in evaluation order."""
    @property
    def warnings(self) -> list[Diagnostic]: ...
    @overload
    def assemble(
        self, t: float | ArrayLike, q: ArrayLike, qd: ArrayLike, sparse: Literal[False] = False
    ) -> tuple[FloatArray, FloatArray]: ...
    @overload
    def assemble(
        self, t: float | ArrayLike, q: ArrayLike, qd: ArrayLike, sparse: Literal[True]
    ) -> tuple[Any, FloatArray]: ...
    def accelerations(
        self, t: float | ArrayLike, q: ArrayLike, qd: ArrayLike, sparse: bool = False
    ) -> FloatArray: ...
    def outputs(self, t: float, q: ArrayLike, qd: ArrayLike) -> dict[str, dict[str, float]]: ...
    def linearize(self, t: float, q: ArrayLike, qd: ArrayLike) -> Linearization: ...
    def simulate(
        self,
        scenario: str | None = None,
        integrator: Integrator | None = None,
        dt: float | None = None,
        t_end: float | None = None,
        set: Mapping[str, float] | None = None,
        progress: bool = True,
        out: str | PathLike[str] | None = None,
        plots: bool = False,
        backend: BackendName = "auto",
        sparse: bool | None = None,
    ) -> SimulationResult: ...

def sweep(
    model_path: str | PathLike[str],
    grid: Mapping[str, Sequence[float] | float] | Any,
    scenario: str | None = None,
    client: Any = None,
    *,
    t_end: float | None = None,
    dt: float | None = None,
    integrator: Integrator | None = None,
    out: str | PathLike[str] | None = None,
    retries: int = 1,
) -> Any:
    """Every case of `grid` (dict: cartesian product; DataFrame: one case a
    row) on a Dask cluster (`client`; None: a LocalCluster here); a pandas
    DataFrame, one row per case: its parameters, the summary's scalars and
    `error` (empty where it ran)."""

__all__: Sequence[str]
