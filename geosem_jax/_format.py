"""Printing coordinates the way KDL (and the paper's listings) print them.

``format_kdl(SE3)`` -> ``[[r00,r01,r02;r10,r11,r12;r20,r21,r22][x,y,z]]``;
``format_kdl(SO3)`` -> ``[r00,r01,r02; r10,r11,r12; r20,r21,r22]``; vectors -> ``[x,y,z]``.
Numbers use 6 significant digits (C++ stream default); round-off below 10 machine epsilons
prints as ``0`` (never ``-0`` or ``6.12323e-17``).
"""

from typing import Any

import numpy as np

from geosem_jax._se3 import SE3
from geosem_jax._so3 import SO3


def _number(value: float, eps: float) -> str:
    if abs(value) < 10 * eps:
        value = 0.0
    return f"{value:.6g}"


def _join(values: Any, eps: float) -> str:
    return ",".join(_number(float(v), eps) for v in np.ravel(values))


def _eps(array: np.ndarray) -> float:
    dtype = array.dtype if np.issubdtype(array.dtype, np.floating) else np.dtype(np.float64)
    return float(np.finfo(dtype).eps)


def format_kdl(coordinates: Any, row_separator: str = ";") -> str:
    """KDL-style text of one (unbatched, concrete) SE3, SO3 or vector."""
    if isinstance(coordinates, (SE3, SO3)) and coordinates.batch_axes:
        name = type(coordinates).__name__
        raise ValueError(
            f"format_kdl prints one {name}, got a batch of shape {coordinates.batch_axes}; "
            f"index one element, e.g. format_kdl(x[0]), or format each: [format_kdl(e) for e "
            f"in x]"
        )
    if isinstance(coordinates, SE3):
        matrix = np.asarray(coordinates.as_matrix())
        eps = _eps(matrix)
        rows = ";".join(_join(matrix[i, :3], eps) for i in range(3))
        return f"[[{rows}][{_join(matrix[:3, 3], eps)}]]"
    if isinstance(coordinates, SO3):
        matrix = np.asarray(coordinates.as_matrix())
        eps = _eps(matrix)
        return "[" + row_separator.join(_join(matrix[i], eps) for i in range(3)) + "]"
    array = np.asarray(coordinates)
    if array.ndim == 2:
        eps = _eps(array)
        return "[" + row_separator.join(_join(row, eps) for row in array) + "]"
    return f"[{_join(array, _eps(array))}]"
