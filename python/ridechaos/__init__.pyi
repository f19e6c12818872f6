"""Type stubs of ridechaos: the nonlinear full-vehicle ride model and its analyses.

Common keyword arguments of the simulating calls:

- ``system``: ``"vehicle"`` (default) or a validation system of :func:`systems`; a
  validation system takes its own parameters as keywords (e.g. ``gamma=0.28`` for
  ``"duffing"``) and has its own default window.
- ``seats``: passengers present, ``"b,a,c,d"`` (11 DOF, default) ... ``"none"`` (7 DOF).
- ``transient``, ``periods``: forcing periods discarded and kept (defaults 300 and 200;
  1000 kept for :func:`classify` and :func:`lyapunov` of the vehicle).
- ``integrator``: ``"rk4"`` (default, ``steps_per_period`` = 200) or ``"dop853"``
  (``rtol`` = 1e-10, ``atol`` = 1e-12).
- ``**params``: vehicle parameters by name (:func:`params`), in their units (kg, N/m, N s/m,
  m, Hz, deg).

Bad input raises ``ValueError`` naming the parameter and the rule. Ctrl-C raises
``KeyboardInterrupt``. Results equal the ``ridechaos`` command line's to the last bit.
"""

from typing import Any, Dict, List, Optional, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

Array = npt.NDArray[np.float64]

class ParamInfo(TypedDict):
    name: str
    unit: str
    default: float
    doc: str

def params() -> List[ParamInfo]:
    """Every vehicle parameter with its unit, the paper's default and its meaning."""

def instructions(choice: Optional[str] = None) -> str:
    """The widest vector instructions the calls use (``"avx512"``, ``"avx2"`` or
    ``"baseline"``); with ``choice`` (``"auto"``, ``"avx512"``, ``"avx2"`` or ``"baseline"``)
    chooses them first. Every choice gives the same results to the last bit."""

def systems() -> List[str]:
    """The systems the analyses run on: ``"vehicle"`` and the validation problems."""

def simulate(
    *,
    system: str = "vehicle",
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    samples_per_period: Optional[int] = None,
    accelerations: bool = False,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> Dict[str, Array]:
    """Integrate from the zero state and return the kept time series.

    Keys: ``t`` (s), every coordinate (m or rad) and velocity (``NAME_dot``, m/s or
    rad/s) by its command-line name, and with ``accelerations=True`` every
    ``NAME_ddot`` (m/s^2 or rad/s^2). ``samples_per_period`` defaults to the RK4 steps per
    period. Equals ``ridechaos simulate``'s ``timeseries.npy`` column by column.
    """

def classify(
    *,
    system: str = "vehicle",
    coord: Optional[str] = None,
    lyapunov: bool = True,
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> Dict[str, Any]:
    """The verdict on the motion with its evidence, the fields of ``ridechaos classify --json``.

    ``verdict`` is ``"equilibrium"``, ``"periodic"``, ``"quasi-periodic"``, ``"chaotic"``
    or ``"diverged"``; ``period`` the period in forcing periods (periodic only);
    ``mle_per_s`` the maximal Lyapunov exponent (1/s); ``evidence`` the section, 0-1 test,
    spectral lines, rotation number and exponent block estimates behind the verdict.
    ``coord`` is the observable of the 0-1 test and the spectrum (default ``z_s``).
    """

class LyapunovResult(TypedDict):
    mle_per_s: float
    converged: bool
    block_mean_per_s: Optional[float]
    standard_error_per_s: Optional[float]
    t: Array
    running: Array

def lyapunov(
    *,
    system: str = "vehicle",
    renormalise_every: int = 1,
    seed: int = 1,
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> LyapunovResult:
    """The maximal Lyapunov exponent (1/s) by the tangent method.

    ``running`` is the running estimate (1/s) at the times ``t`` (s since the transient),
    one per renormalisation (every ``renormalise_every`` periods); the block mean and its
    standard error over the second half tell whether it converged.
    """

def poincare(
    *,
    system: str = "vehicle",
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> Dict[str, Array]:
    """The stroboscopic Poincare section: the whole state at ``t = n T`` over the kept window.

    Keys: ``t`` (s) and every state name. ``T`` is the forcing period (1 s for the
    autonomous Lorenz and Rossler flows).
    """

def spectrum(
    *,
    system: str = "vehicle",
    coord: Optional[str] = None,
    segment: Optional[int] = None,
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> Dict[str, Array]:
    """The one-sided power spectral density of ``coord`` over the kept window.

    Sampled 64 times per forcing period; a Hann-windowed periodogram, or Welch's average of
    segments of ``segment`` samples. Keys: ``freq_hz``, ``psd`` (unit^2/Hz) and
    ``power_db`` (dB relative to 1 unit^2/Hz, floored at -300 dB).
    """

class SectionSamples(TypedDict):
    param: Array
    value: Array

class BifurcationResult(TypedDict):
    index: List[int]
    param: Array
    verdict: List[str]
    period: List[Optional[int]]
    mle_per_s: Array
    zero_one_k: Array
    distinct_points: List[Optional[int]]
    samples: Dict[str, SectionSamples]

def bifurcation(
    *,
    param: str,
    values: Sequence[float],
    coord: Sequence[str] = ("z_s",),
    mode: str = "continuation",
    direction: str = "up",
    lyapunov: bool = False,
    max_step: Optional[float] = None,
    threads: Optional[int] = None,
    seats: Optional[str] = None,
    transient: Optional[int] = None,
    periods: Optional[int] = None,
    integrator: Optional[str] = None,
    steps_per_period: Optional[int] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    **params: float,
) -> BifurcationResult:
    """A bifurcation diagram of the vehicle over ``param``.

    ``values``: any finite, ascending, evenly spaced array (``numpy.linspace``,
    ``numpy.arange``), the grid ``values[0] + i * step`` of ``ridechaos bifurcation --from
    --to --step``; any other array raises ``ValueError`` naming the rule it breaks. ``mode``: ``"continuation"`` (each point starts from
    the end state of the previous one, the paper's method) or ``"independent"`` (every point
    from the zero state, in parallel on ``threads`` workers); ``direction``: ``"up"`` or
    ``"down"``. Per point (in visiting order): ``param``, ``verdict``, ``period``,
    ``mle_per_s`` (with ``lyapunov=True``: the tangent method's estimate, at a ``periodic``
    point its orbit's Floquet exponent ``ln max|mu| / (period T)``; NaN otherwise),
    ``zero_one_k`` (NaN when the test
    did not run), ``distinct_points``; ``samples[coord]`` holds the section samples as the
    rows of ``bifurcation.csv``. Ctrl-C stops starting points and raises
    ``KeyboardInterrupt``.
    """
