"""Adapters that put jaxlie groups and NumPy matrices under the semantic relations (§7).

Registered on import (``geosem_jax._coordinate_adapters`` imports this module the first time
it meets a jaxlie or NumPy value as Pose/Orientation coordinates):

- ``jaxlie.SE3`` (Pose) and ``jaxlie.SO3`` (Orientation): jaxlie's own ``@``, ``inverse``,
  ``rotation``, ``translation``; batched, jittable (they are pytrees).
- ``numpy.ndarray`` ``(*batch, 4, 4)`` homogeneous matrices (Pose) and ``(*batch, 3, 3)``
  rotation matrices (Orientation): ``np.matmul`` and transposes, no JAX dispatch — the
  low-latency path for single poses outside ``jit`` (``benchmarks/interop.py``). NumPy
  arrays do not pass through jax transformations: inside ``jit`` use ``gs.SE3`` or jaxlie.

Construction validates through this library's own constructors (``SE3.from_matrix``,
``SE3.from_parameters``, …), so the checks and messages are those of ``gs.SE3``/``gs.SO3``.
"""

from typing import Any

import jax
import numpy as np

from geosem_jax._base import batch_index
from geosem_jax._coordinate_adapters import RotationAdapter, TransformAdapter, register_coordinates
from geosem_jax._se3 import SE3
from geosem_jax._so3 import SO3
from geosem_jax._validation import check_dtype


def _same_type(a: Any, b: Any, kind: str) -> None:
    if type(b) is not type(a):
        raise TypeError(
            f"cannot compose {kind} coordinates of type {type(a).__name__} with "
            f"{type(b).__name__}; convert one of them (geosem_jax.interop)"
        )


# -- jaxlie -----------------------------------------------------------------------------------


class _JaxlieMethods:
    """What jaxlie's SO3 and SE3 share: batch axes, indexing, ``@``, ``inverse``."""

    def batch_axes(self, element: Any) -> tuple[int, ...]:
        return tuple(element.get_batch_axes())

    def index(self, element: Any, index: Any) -> Any:
        if not element.get_batch_axes():
            raise IndexError(f"cannot index an unbatched jaxlie.{type(element).__name__}")
        return jax.tree_util.tree_map(lambda leaf: leaf[batch_index(index)], element)

    def compose(self, a: Any, b: Any) -> Any:
        _same_type(a, b, "jaxlie")
        return a @ b

    def inverse(self, a: Any) -> Any:
        return a.inverse()

    def apply(self, a: Any, points: Any) -> Any:
        return a @ points

    def to_native(self, a: Any) -> Any:
        from geosem_jax.interop._jaxlie import from_jaxlie

        return from_jaxlie(a)


class JaxlieSE3Adapter(_JaxlieMethods, TransformAdapter):
    """``jaxlie.SE3`` as Pose coordinates."""

    def validate(self, element: Any) -> Any:
        self.to_native(element)  # the checks of gs.SE3.from_parameters (unit quaternion, ...)
        return element

    def rotation(self, a: Any) -> Any:
        return a.rotation()

    def translation(self, a: Any) -> Any:
        return a.translation()


class JaxlieSO3Adapter(_JaxlieMethods, RotationAdapter):
    """``jaxlie.SO3`` as Orientation coordinates."""

    def validate(self, element: Any) -> Any:
        self.to_native(element)
        return element

    def with_translation(self, rotation: Any, translation: Any) -> Any:
        import jaxlie

        return jaxlie.SE3.from_rotation_and_translation(rotation, translation)


# -- NumPy matrices ---------------------------------------------------------------------------


def _float(matrix: np.ndarray, name: str) -> np.ndarray:
    """A private, read-only float copy of the user's matrix (issue 28.13: mutating the
    caller's array afterwards must not change the relation behind its checks); complex and
    half precision refused (``check_dtype``), integers converted exactly to float64."""
    dtype = np.dtype(matrix.dtype)
    if np.issubdtype(dtype, np.integer) or dtype == np.bool_:
        if np.any(np.abs(matrix.astype(np.float64)) >= 2.0**53):
            raise ValueError(f"{name} holds integers beyond ±2**53; pass floating-point values")
        copy = matrix.astype(np.float64)
    else:
        check_dtype(name, dtype)
        copy = np.array(matrix, copy=True)
    copy.setflags(write=False)
    return copy


class _NumpyMethods:
    """NumPy matrices ``(*batch, n, n)``: batch axes, indexing and ``np.matmul``."""

    def batch_axes(self, element: Any) -> tuple[int, ...]:
        return tuple(element.shape[:-2])

    def index(self, element: Any, index: Any) -> Any:
        if element.ndim == 2:
            raise IndexError("cannot index an unbatched matrix")
        index = index if isinstance(index, tuple) else (index,)
        tail = (slice(None), slice(None)) if any(i is Ellipsis for i in index) else (Ellipsis,)
        return element[(*index, *tail)]

    def compose(self, a: Any, b: Any) -> Any:
        _same_type(a, b, "NumPy")
        return np.matmul(a, b)


class NumpyTransformAdapter(_NumpyMethods, TransformAdapter):
    """``numpy.ndarray`` homogeneous matrices ``(*batch, 4, 4)`` as Pose coordinates."""

    def validate(self, element: Any) -> Any:
        element = _float(element, "Pose coordinates (a NumPy homogeneous matrix)")
        SE3.from_matrix(element)  # shape, finiteness, rotation block and bottom row
        return element

    def inverse(self, a: Any) -> Any:
        # [R t; 0 1]^-1 = [R^T -R^T t; 0 1]
        rt = np.swapaxes(a[..., :3, :3], -1, -2)
        out = np.zeros_like(a)
        out[..., :3, :3] = rt
        out[..., :3, 3] = -np.matmul(rt, a[..., :3, 3, None])[..., 0]
        out[..., 3, 3] = 1.0
        return out

    def apply(self, a: Any, points: Any) -> Any:
        p = np.asarray(points)[..., None]
        return np.matmul(a[..., :3, :3], p)[..., 0] + a[..., :3, 3]

    def to_native(self, a: Any) -> Any:
        return SE3.from_matrix(a)

    def rotation(self, a: Any) -> Any:
        return a[..., :3, :3].copy()

    def translation(self, a: Any) -> Any:
        return a[..., :3, 3].copy()


class NumpyRotationAdapter(_NumpyMethods, RotationAdapter):
    """``numpy.ndarray`` rotation matrices ``(*batch, 3, 3)`` as Orientation coordinates."""

    def validate(self, element: Any) -> Any:
        element = _float(element, "Orientation coordinates (a NumPy rotation matrix)")
        SO3.from_matrix(element)  # shape, finiteness, R^T R == I and det R > 0
        return element

    def inverse(self, a: Any) -> Any:
        return np.swapaxes(a, -1, -2).copy()

    def apply(self, a: Any, points: Any) -> Any:
        return np.matmul(a, np.asarray(points)[..., None])[..., 0]

    def to_native(self, a: Any) -> Any:
        return SO3.from_matrix(a)

    def with_translation(self, rotation: Any, translation: Any) -> Any:
        t = np.asarray(translation)
        batch = np.broadcast_shapes(rotation.shape[:-2], t.shape[:-1])
        out = np.zeros((*batch, 4, 4), np.result_type(rotation.dtype, t.dtype))
        out[..., :3, :3] = rotation
        out[..., :3, 3] = t
        out[..., 3, 3] = 1.0
        return out


def _register() -> None:
    try:
        import jaxlie
    except ImportError:
        pass
    else:
        register_coordinates(jaxlie.SE3, JaxlieSE3Adapter())
        register_coordinates(jaxlie.SO3, JaxlieSO3Adapter())
    register_coordinates(np.ndarray, NumpyTransformAdapter())
    register_coordinates(np.ndarray, NumpyRotationAdapter())


_register()
