"""The matrix Lie group interface ([`LieGroup`][]) and the machinery SO3 and SE3 share.

[`LieGroup`][] declares the whole interface both groups implement (as jaxlie's
``MatrixLieGroup``): dimensions declared once (``matrix_dim``, ``parameters_dim``,
``tangent_dim``, ``storage_dim``), constructors, accessors, group operations, tangent-space
maps and Jacobians; what can be written once for both groups is written here (identity,
composition dispatch, the four Jacobians from one ``_jacobian``, batching, indexing, pytree,
pickling). A batch of elements is one parameter array ``(*batch_axes, storage_dim)``, the
pytree's single leaf (why: the README's "Storage" convention); CasADi elements hold a tuple
of scalar expressions.
"""

import abc
import functools
from collections.abc import Callable
from typing import Any, ClassVar, Self, TypeVar

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend, backend_for, interleave_lanes
from geosem_jax._validation import check_index, real_array

_Constructor = TypeVar("_Constructor", bound=Callable[..., Any])


def accepts_shape_structs(constructor: _Constructor) -> _Constructor:
    """Let a classmethod constructor take ``jax.ShapeDtypeStruct`` arrays: it is then traced
    under ``jax.eval_shape`` and returns an element without numbers (for ``gs.check``)."""

    @functools.wraps(constructor)
    def wrapper(cls: Any, *args: Any, **kwargs: Any) -> Any:
        leaves = jax.tree_util.tree_leaves((args, kwargs))
        if any(isinstance(leaf, jax.ShapeDtypeStruct) for leaf in leaves):
            return jax.eval_shape(lambda *a, **k: constructor(cls, *a, **k), *args, **kwargs)
        return constructor(cls, *args, **kwargs)

    return wrapper  # type: ignore[return-value]


def batch_index(index: Any) -> tuple[Any, ...]:
    """``index`` for the batch axes of an array whose last axis holds a group/vector element."""
    index = index if isinstance(index, tuple) else (index,)
    if any(i is Ellipsis for i in index):
        return (*index, slice(None))
    return (*index, Ellipsis)


class LieGroup(abc.ABC):
    """Base of [`SO3`][] and [`SE3`][]: immutable, jittable pytrees with batch axes."""

    __slots__ = ("_p",)
    _p: Any
    """JAX: the parameters array ``(*batch, parameters_dim)``; CasADi: a tuple of scalars."""

    matrix_dim: ClassVar[int]
    """Size of the square matrix representation."""
    parameters_dim: ClassVar[int]
    """Number of parameters (components)."""
    storage_dim: ClassVar[int]
    """Length of the stored last axis: ``parameters_dim`` padded with zeros to a power of two."""
    tangent_dim: ClassVar[int]
    """Dimension of the tangent space (the Lie algebra)."""
    space_dim: ClassVar[int] = 3
    """Dimension of the points the group acts on."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            f"construct {type(self).__name__} through one of its named constructors "
            f"(identity, from_matrix, from_quaternion_wxyz, exp, ...)"
        )

    # -- construction without validation (internal; also pytree unflatten) ------------------
    @classmethod
    def _from_stored(cls, stored: Any) -> Self:
        obj = object.__new__(cls)
        object.__setattr__(obj, "_p", stored)
        return obj

    @classmethod
    def _from_components(cls, components: tuple[Any, ...], interleaved: bool = False) -> Self:
        """From ``parameters_dim`` components (broadcast against each other); JAX arrays
        packed by `interleave_lanes` when ``interleaved``."""
        ops = backend_for(*components)
        if ops.is_jax:
            padding = (0.0,) * (cls.storage_dim - cls.parameters_dim)
            pack = interleave_lanes if interleaved else ops.vector
            return cls._from_stored(pack(tuple(components) + padding))
        return cls._from_stored(tuple(components))

    @classmethod
    def _from_parameters_array(cls, parameters: np.ndarray) -> Self:
        """From a NumPy array ``(*batch, parameters_dim)`` of valid parameters (no checks, no
        JAX dispatch: host-side solvers hand their results back through this)."""
        extra = cls.storage_dim - cls.parameters_dim
        if extra:
            padding = np.zeros((*parameters.shape[:-1], extra), parameters.dtype)
            parameters = np.concatenate([parameters, padding], axis=-1)
        return cls._from_stored(parameters)

    def _parameters_numpy(self) -> np.ndarray:
        """The parameters ``(*batch, parameters_dim)`` of a concrete element as a NumPy array
        (no JAX dispatch)."""
        return np.asarray(self._p)[..., : self.parameters_dim]

    _from_broadcast_components = _from_components

    @property
    def _c(self) -> tuple[Any, ...]:
        """The components, each of shape ``batch_axes``."""
        p = self._p
        if isinstance(p, tuple):
            return p
        return tuple(jnp.unstack(p, axis=-1))[: self.parameters_dim]

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    # -- pytree -------------------------------------------------------------------------------
    def tree_flatten(self) -> tuple[tuple[Any, ...], None]:
        """JAX's pytree protocol: the one parameter array is the only leaf, no aux data."""
        return (self._p,), None

    @classmethod
    def tree_unflatten(cls, aux: None, children: tuple[Any, ...]) -> Self:
        """JAX's pytree protocol: the group element whose parameter array is ``children[0]``."""
        return cls._from_stored(children[0])

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        jax.tree_util.register_pytree_node_class(cls)

    # -- batching -----------------------------------------------------------------------------
    @property
    def ops(self) -> Backend:
        """The backend (JAX or CasADi) that holds the components."""
        return backend_for(*self._p) if isinstance(self._p, tuple) else backend_for()

    @property
    def batch_axes(self) -> tuple[int, ...]:
        """The leading batch shape (``()`` for a single element)."""
        if isinstance(self._p, tuple):
            return ()
        return tuple(self._p.shape[:-1])

    @property
    def shape(self) -> tuple[int, ...]:
        """Alias of [`batch_axes`][]."""
        return self.batch_axes

    @property
    def dtype(self) -> Any:
        """The floating dtype of the components."""
        if isinstance(self._p, tuple):
            return np.dtype(np.float64)
        return self._p.dtype

    def __getitem__(self, index: Any) -> Self:
        if not self.batch_axes:
            raise IndexError(f"cannot index an unbatched {type(self).__name__}")
        check_index(self.batch_axes, index, type(self).__name__)
        return type(self)._from_stored(self._p[batch_index(index)])

    def __len__(self) -> int:
        if not self.batch_axes:
            raise TypeError(f"len() of an unbatched {type(self).__name__}")
        return self.batch_axes[0]

    @classmethod
    def abstract(cls, batch_axes: tuple[int, ...] = (), dtype: Any = None) -> Self:
        """An element whose components are ``jax.ShapeDtypeStruct``s, for checks without numbers.

        ``gs.check(fn, gs.Pose(semantics, gs.SE3.abstract((1000,))))`` traces ``fn`` only.
        """
        return jax.eval_shape(lambda: cls.identity(batch_axes, dtype))

    def broadcast_to(self, batch_axes: tuple[int, ...]) -> Self:
        """This element repeated over ``batch_axes`` (numpy broadcasting rules)."""
        return type(self)._from_stored(jnp.broadcast_to(self._p, (*batch_axes, self.storage_dim)))

    # -- pickling, copying, conversion --------------------------------------------------------
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # __setattr__ is disabled, so rebuild from the stored leaf (pickle, copy, deepcopy).
        return (_rebuild, (type(self), self._p))

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        """``np.asarray(x)``: the parameters ``(*batch, parameters_dim)``."""
        array = self._parameters_numpy()
        return array.astype(dtype) if dtype is not None else array

    def __jax_array__(self) -> Any:
        raise TypeError(
            f"a {type(self).__name__} is a pytree of group parameters, not an array; use "
            f".parameters() (shape (*batch, {self.parameters_dim})) or .as_matrix() "
            f"(shape (*batch, {self.matrix_dim}, {self.matrix_dim}))"
        )

    # -- the interface ------------------------------------------------------------------------
    @classmethod
    def identity(cls, batch_axes: tuple[int, ...] = (), dtype: Any = None) -> Self:
        """The identity element, repeated over ``batch_axes``."""
        one = jnp.ones(batch_axes, dtype=dtype)
        zero = jnp.zeros(batch_axes, dtype=dtype)
        return cls._from_components((one,) + (zero,) * (cls.parameters_dim - 1))

    @classmethod
    @abc.abstractmethod
    def from_matrix(cls, matrix: Any) -> Self:
        """From matrices ``(*batch, matrix_dim, matrix_dim)``; others raise ``ValueError``."""

    @classmethod
    @abc.abstractmethod
    def from_quaternion_wxyz(cls, wxyz: Any, *args: Any, **kwargs: Any) -> Self:
        """From (rounded) unit quaternions ``wxyz`` ``(*batch, 4)``."""

    @classmethod
    @abc.abstractmethod
    def from_quaternion_xyzw(cls, xyzw: Any, *args: Any, **kwargs: Any) -> Self:
        """From (rounded) unit quaternions in the ROS/scipy order ``xyzw`` ``(*batch, 4)``."""

    @classmethod
    @abc.abstractmethod
    def from_rpy(cls, roll: Any, pitch: Any, yaw: Any, *args: Any, **kwargs: Any) -> Self:
        """KDL's ``Rotation::RPY(roll, pitch, yaw)``."""

    @classmethod
    @abc.abstractmethod
    def from_euler_zyx(cls, z: Any, y: Any, x: Any, *args: Any, **kwargs: Any) -> Self:
        """KDL's ``Rotation::EulerZYX(z, y, x)``."""

    @classmethod
    @abc.abstractmethod
    def from_axis_angle(cls, axis: Any, angle: Any, *args: Any, **kwargs: Any) -> Self:
        """Rotation by ``angle`` about ``axis``."""

    @classmethod
    @abc.abstractmethod
    def exp(cls, tangent: Any) -> Self:
        """``exp(hat(tangent))`` for tangents ``(*batch, tangent_dim)``."""

    @classmethod
    @abc.abstractmethod
    def sample_uniform(
        cls, key: jax.Array, batch_axes: tuple[int, ...] = (), dtype: Any = None
    ) -> Self:
        """Random elements (uniform rotations)."""

    def parameters(self) -> Any:
        """The parameters ``(*batch, parameters_dim)`` (the storage without its padding)."""
        if isinstance(self._p, tuple):
            return self.ops.vector(self._p)
        return self._p[..., : self.parameters_dim]

    @property
    @abc.abstractmethod
    def wxyz_components(self) -> tuple[Any, Any, Any, Any]:
        """The rotation's quaternion components ``(w, x, y, z)``."""

    @abc.abstractmethod
    def rotation(self) -> Any:
        """The rotation part, an ``SO3``."""

    @abc.abstractmethod
    def translation(self) -> Any:
        """The translation part ``(*batch, 3)``."""

    def as_quaternion_wxyz(self) -> Any:
        """The rotation as unit quaternions ``wxyz``, shape ``(*batch, 4)``."""
        return self.rotation().parameters()

    def as_quaternion_xyzw(self) -> Any:
        """The rotation as unit quaternions ``xyzw`` (ROS/scipy order), shape ``(*batch, 4)``."""
        w, x, y, z = self.wxyz_components
        return self.ops.vector((x, y, z, w))

    @abc.abstractmethod
    def as_rpy(self) -> Any:
        """The rotation's roll, pitch, yaw (KDL ``GetRPY``)."""

    @abc.abstractmethod
    def as_matrix(self) -> Any:
        """The matrix representation, shape ``(*batch, matrix_dim, matrix_dim)``."""

    @abc.abstractmethod
    def log(self) -> Any:
        """Tangents ``(*batch, tangent_dim)`` with ``exp(x.log()) == x``."""

    @abc.abstractmethod
    def adjoint(self) -> Any:
        """``Ad_x`` ``(*batch, tangent_dim, tangent_dim)``: ``x @ exp(t) == exp(Ad_x t) @ x``."""

    @abc.abstractmethod
    def inverse(self) -> Self:
        """The group inverse: ``x @ x.inverse() == identity``."""

    @abc.abstractmethod
    def apply(self, points: Any) -> Any:
        """The group action on points of shape ``(*batch, 3)``."""

    @abc.abstractmethod
    def normalize(self) -> Self:
        """The same element with its quaternion renormalised."""

    def __matmul__(self, other: Any) -> Any:
        if isinstance(other, LieGroup):
            return self.compose(other)
        return self.apply(other)

    def compose(self, other: Self) -> Self:
        """The group product ``self @ other`` (matrix order)."""
        if type(other) is not type(self):
            raise TypeError(
                f"cannot compose {type(self).__name__} with {type(other).__name__}; "
                f"`@` takes a {type(self).__name__} or points of shape (*batch, 3)"
            )
        result = type(self)._from_components(self._compose_components(self._c, other._c))
        if isinstance(result._p, jax.core.Tracer):
            # Each traced product is its own kernel (issue 28.14): XLA:CPU fused a chain of
            # products into one loop whose body grew with the chain, and compiled it in time
            # superlinear in its length (200 products: 37 s, jaxlie 0.76 s). The barrier
            # leaves values and derivatives unchanged (benchmarks/lie.py, row compose_chain).
            result = type(self)._from_stored(jax.lax.optimization_barrier(result._p))
        return result

    @staticmethod
    @abc.abstractmethod
    def _compose_components(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
        """The group product on stored components."""

    def _points(self, points: Any) -> tuple[Backend, tuple[Any, Any, Any]]:
        """The backend and the components of points ``(*batch, 3)`` this element acts on."""
        ops = backend_for(points, *self._c)
        if ops.is_jax:
            points = real_array("points", points, (3,), finite=False)
        return ops, ops.unstack(points, 3)

    # -- tangent space ------------------------------------------------------------------------
    @staticmethod
    @abc.abstractmethod
    def hat(tangent: Any) -> Any:
        """The Lie-algebra matrix ``(*batch, matrix_dim, matrix_dim)`` of a tangent."""

    @staticmethod
    @abc.abstractmethod
    def vee(matrix: Any) -> Any:
        """Inverse of [`hat`][]: ``vee(hat(t)) == t``."""

    @staticmethod
    def _matrix_entries(matrix: Any, entries: tuple[tuple[int, int], ...]) -> Any:
        """The vector ``(matrix[i, j] for i, j in entries)``, batched over leading axes."""
        ops = backend_for(matrix)
        if ops.is_jax:
            return jnp.stack([matrix[..., i, j] for i, j in entries], axis=-1)
        return ops.vector(tuple(matrix[i, j] for i, j in entries))

    @classmethod
    @abc.abstractmethod
    def _jacobian(cls, tangent: Any, sign: float, inverse: bool) -> Any:
        """``J_l(sign * tangent)``, or its inverse."""

    @classmethod
    def left_jacobian(cls, tangent: Any) -> Any:
        """``J_l(t)``: ``exp(t + d) ≈ exp(J_l d) @ exp(t)``, shape ``(*batch, n, n)``."""
        return cls._jacobian(tangent, 1.0, False)

    @classmethod
    def right_jacobian(cls, tangent: Any) -> Any:
        """``J_r(t) = J_l(-t)``: ``exp(t + d) ≈ exp(t) @ exp(J_r d)``."""
        return cls._jacobian(tangent, -1.0, False)

    @classmethod
    def left_jacobian_inverse(cls, tangent: Any) -> Any:
        """``J_l(t)^-1``."""
        return cls._jacobian(tangent, 1.0, True)

    @classmethod
    def right_jacobian_inverse(cls, tangent: Any) -> Any:
        """``J_r(t)^-1 = J_l(-t)^-1``."""
        return cls._jacobian(tangent, -1.0, True)

    def __repr__(self) -> str:
        ops = self.ops
        if (
            ops.is_jax
            and isinstance(self._p, jax.Array)
            and not isinstance(self._p, jax.core.Tracer)
        ):
            try:
                matrix = np.asarray(self.as_matrix())
                return f"{type(self).__name__}(batch_axes={self.batch_axes}, matrix=\n{matrix})"
            except TypeError:
                pass
        return f"{type(self).__name__}(parameters={self._p})"


def _rebuild(cls: type[LieGroup], stored: Any) -> LieGroup:
    """Unpickle: the element of ``cls`` with this stored leaf."""
    return cls._from_stored(stored)
