"""Shared machinery of the matrix Lie groups: storage, pytree protocol, batching, ``@``.

Storage (measured, ``benchmarks/lie.py``): a batch of group elements is ONE interleaved array
of parameters, shape ``(*batch_axes, storage_dim)`` — ``wxyz`` for SO3 (4), ``wxyz_xyz``
and one zero for SE3 (8) — the pytree's single leaf. The kernels read it as components
(``moveaxis(p, -1, 0)``) and write it back by stacking on a new leading axis and moving it
last; XLA:CPU compiles a whole operation to one fused loop. The zero pads SE3's row to a
power-of-two stride: de-interleaving rows of 7 floats costs the vectorised loops many
two-source permutes, rows of 8 a few (SE3 compose ~1.5x faster, for one more float of
memory). Separate component leaves cost one kernel per output component, each re-reading
the inputs (~2x slower compose and inverse). ``parameters()`` drops the padding. CasADi
elements keep their parameters as a tuple of scalar expressions.
"""

import abc
import functools
from collections.abc import Callable
from typing import Any, ClassVar, Self, TypeVar

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._backend import Backend, backend_for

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
    """Base of :class:`SO3` and :class:`SE3`: immutable, jittable pytrees with batch axes."""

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
    def _from_components(cls, components: tuple[Any, ...]) -> Self:
        """From ``parameters_dim`` components (broadcast against each other)."""
        ops = backend_for(*components)
        if ops.is_jax:
            padding = (0.0,) * (cls.storage_dim - cls.parameters_dim)
            return cls._from_stored(ops.vector(tuple(components) + padding))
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
        return (self._p,), None

    @classmethod
    def tree_unflatten(cls, aux: None, children: tuple[Any, ...]) -> Self:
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
        """Alias of :attr:`batch_axes`."""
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
        return jax.eval_shape(lambda: cls.identity(batch_axes, dtype))  # type: ignore[attr-defined]

    def broadcast_to(self, batch_axes: tuple[int, ...]) -> Self:
        """This element repeated over ``batch_axes`` (numpy broadcasting rules)."""
        return type(self)._from_stored(jnp.broadcast_to(self._p, (*batch_axes, self.storage_dim)))

    # -- group operations ---------------------------------------------------------------------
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
        return type(self)._from_components(self._compose_components(self._c, other._c))

    @staticmethod
    @abc.abstractmethod
    def _compose_components(a: tuple[Any, ...], b: tuple[Any, ...]) -> tuple[Any, ...]:
        """The group product on stored components."""

    @abc.abstractmethod
    def apply(self, points: Any) -> Any:
        """The group action on points of shape ``(*batch, 3)``."""

    @abc.abstractmethod
    def as_matrix(self) -> Any:
        """The matrix representation, shape ``(*batch, n, n)``."""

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
