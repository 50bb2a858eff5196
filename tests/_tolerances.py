"""The one dtype-keyed tolerance table of the test suite.

Every numerical comparison in the tests takes its tolerance from :data:`TOL` (through
:func:`tolerance` or the ``tol`` fixture of ``conftest.py``), never from a bare literal, so that
the whole suite tightens or loosens in one place.
"""

import dataclasses
from typing import Any

import numpy as np


@dataclasses.dataclass(frozen=True)
class Tolerance:
    """How close two results of one floating dtype must be, by kind of comparison.

    All are used both as absolute and as relative tolerance (``atol = rtol``), on quantities of
    order one (rotation matrices, unit quaternions, tangents with angles in ``[0, pi]`` and
    translations in ``[-1, 1]``), unless the field says otherwise.
    """

    value: float
    """Results of a handful of group operations against each other or a closed form."""
    jit: float
    """The same computation jitted and eager (differences from XLA fusion and rounding only)."""
    jacobian: float
    """Analytic Jacobians against ``jax.jacfwd`` of the maps that define them."""
    finite_difference: float
    """Analytic Jacobians against central finite differences of step :attr:`fd_step`."""
    fd_step: float
    """Step of the central finite differences (error ~ step**2 + eps / step)."""
    series: float
    """Relative error allowed of a small-angle result against the float64 reference."""
    oracle: float
    """Against an independent implementation (pinocchio, scipy) in the same dtype; in float64
    looser than :attr:`value` for the oracle's own approximations: near pi pinocchio's log6
    and Jlog3 miss the exact answer by up to ~1e-11 (ours by ~4e-16)."""
    dynamics: float = 0.0
    """Dynamics (torques of order 1-100, mass matrices, accelerations) against pinocchio in
    float64, or float32 against float64; absolute and relative."""


TOL: dict[np.dtype, Tolerance] = {
    np.dtype(np.float32): Tolerance(
        value=2e-5,
        jit=2e-6,
        jacobian=2e-5,
        finite_difference=5e-2,
        fd_step=1e-3,
        series=1e-6,
        oracle=2e-5,
        dynamics=2e-3,
    ),
    np.dtype(np.float64): Tolerance(
        value=1e-12,
        jit=1e-13,
        jacobian=1e-12,
        finite_difference=1e-8,
        fd_step=1e-5,
        series=1e-14,
        oracle=1e-10,
        dynamics=1e-9,
    ),
}


def tolerance(dtype: Any) -> Tolerance:
    """The tolerances of a floating dtype (``np.float32``, ``jnp.float64``, an array's dtype)."""
    return TOL[np.dtype(dtype)]
