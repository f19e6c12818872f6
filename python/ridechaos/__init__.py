"""ridechaos: the nonlinear full-vehicle ride model of Fakhraei et al. (2017) and the
validation systems with known answers; simulate, analyse and sweep them from Python.

Every call takes the model's parameters as keyword arguments (``rc.params()`` lists them,
with units and defaults), ``seats`` (``"b,a,c,d"`` = 11 DOF ... ``"none"`` = 7 DOF),
``transient`` and ``periods`` (forcing periods discarded and kept), ``integrator``
(``"rk4"`` or ``"dop853"``), ``steps_per_period``, ``rtol`` and ``atol``; the analyses also
take ``system=`` (``rc.systems()``). Results equal those of the ``ridechaos`` command line
on the same case to the last bit. Bad input raises ``ValueError`` naming the parameter and
the rule; Ctrl-C interrupts a call. The model and the analyses are documented in
docs/model.md and docs/analyses.md of the repository.
"""

from ._native import (
    __version__,
    bifurcation,
    classify,
    instructions,
    lyapunov,
    params,
    poincare,
    simulate,
    spectrum,
    systems,
)

__all__ = [
    "__version__",
    "bifurcation",
    "classify",
    "instructions",
    "lyapunov",
    "params",
    "poincare",
    "simulate",
    "spectrum",
    "systems",
]
