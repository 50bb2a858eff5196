"""``IKOptions``: the one options object of both IK solvers, validated field by field."""

import dataclasses
import math
import numbers
from collections.abc import Iterator, Mapping
from typing import Any

import jax
import numpy as np

DEFAULT_TOLERANCES: dict[np.dtype, tuple[float, float]] = {
    np.dtype(np.float32): (1e-5, 1e-4),
    np.dtype(np.float64): (1e-6, 1e-6),
}
"""``(position m, rotation rad)`` defaults by the dtype of the targets.

float32: forward kinematics of a ~1 m arm rounds to ~1e-6 m (a few ulps of 6e-8 on each of
~10 chained products), which is the floor the iterations can reach; 1e-5 m leaves a 10x margin,
and 1e-4 rad is the same displacement (1e-5 m) seen at a 0.1 m lever. float64: 1e-6 m and
1e-6 rad, far above its rounding (~1e-15), as tight as a task usually asks."""

LEGACY_NAMES = {"initial_damping": "damping", "tolerance": "solver_tolerance"}
"""Keyword arguments of the earlier ``solve_ik``/``solve_ik_casadi`` and their fields."""


class FrozenMapping(Mapping[str, Any]):
    """A read-only, hashable, picklable ``{name: value}`` (the mappings of [`IKOptions`][]:
    validated once, they cannot change behind the checks)."""

    __slots__ = ("_items",)
    _items: dict[str, Any]

    def __init__(self, items: Mapping[str, Any] | None = None) -> None:
        object.__setattr__(self, "_items", dict(items or {}))

    def __getitem__(self, name: str) -> Any:
        return self._items[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("FrozenMapping is read-only")

    def __hash__(self) -> int:
        return hash(tuple(sorted((k, _hashable(v)) for k, v in self._items.items())))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return dict(self._items) == dict(other.items())

    def __repr__(self) -> str:
        return repr(self._items)

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (FrozenMapping, (self._items,))


def _hashable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return (value.shape, str(value.dtype), value.tobytes())
    if isinstance(value, list | tuple):
        return tuple(_hashable(v) for v in value)
    if isinstance(value, Mapping):
        return tuple(sorted((k, _hashable(v)) for k, v in value.items()))
    try:
        hash(value)
    except TypeError:
        return repr(value)
    return value


@dataclasses.dataclass(frozen=True, eq=False)
class IKOptions:
    """Options of [`solvers.solve_ik`][] and [`solvers.solve_ik_casadi`][].

    Every field is checked on construction (``ValueError`` naming the field); fields the
    model must confirm (``locked_joints`` names, ``rest`` shape) are checked when solving.
    ``IKOptions(num_seeds=4).replace(max_iterations=10)`` derives a variant. Options are
    immutable (``rest`` and ``key`` are stored as read-only copies, ``locked_joints`` and
    ``nlpsol_options`` as read-only mappings), compare by value (``==``) and hash.
    """

    max_iterations: int | None = None
    """Iterations per start: LM steps (``None``: 30) or IPOPT iterations (``None``: 200)."""
    num_seeds: int = 1
    """Starts per target in the first pass: ``q0`` and ``num_seeds - 1`` random joint vectors."""
    restart_seeds: tuple[int, ...] = (2, 8, 32)
    """Random starts per *still unconverged* target in each further pass (``()``: none). A
    restart keeps the best joints so far except those that move a target still missed."""
    position_tolerance: float | None = None
    """Metres; ``None``: by the targets' dtype ([`DEFAULT_TOLERANCES`][])."""
    rotation_tolerance: float | None = None
    """Radians; ``None``: by the targets' dtype ([`DEFAULT_TOLERANCES`][])."""
    damping: float = 1e-3
    """Initial LM damping, relative to the squared residual."""
    locked_joints: Mapping[str, float] = dataclasses.field(default_factory=dict)
    """``{joint name: value}``: joints held at a value; the others are solved for. Values
    are real numbers (Python, NumPy or concrete 0-d JAX arrays), stored as floats."""
    rest: Any = None
    """Rest joint values ``(dof,)`` the solution is drawn towards (redundant robots)."""
    rest_weight: float = 0.1
    """Weight of ``|q - rest|²`` against the task cost; it halves every LM iteration, so the
    targets are met exactly in the end (used only with ``rest``)."""
    chunk_size: int | None = None
    """Solve batches in chunks of this many targets (``lax.map``): bounded memory."""
    key: Any = None
    """PRNG key of the random starts: ``jax.random.PRNGKey(seed)`` (two ``uint32`` words),
    ``jax.random.key(seed)`` (a threefry key) or ``None`` (``PRNGKey(0)``)."""
    solver: str = "ipopt"
    """``solve_ik_casadi``: the CasADi ``nlpsol`` plugin."""
    solver_tolerance: float = 1e-14
    """``solve_ik_casadi``: the NLP solver's own convergence tolerance."""
    nlpsol_options: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    """``solve_ik_casadi``: extra ``nlpsol`` options (e.g. ``{"ipopt.linear_solver": ...}``)."""

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.max_iterations is not None:
            set_(self, "max_iterations", _integer("max_iterations", self.max_iterations, 1))
        set_(self, "num_seeds", _integer("num_seeds", self.num_seeds, 1))
        seeds = self.restart_seeds
        if isinstance(seeds, str) or not isinstance(seeds, tuple | list):
            raise ValueError(f"restart_seeds must be a tuple of integers >= 1, got {seeds!r}")
        set_(
            self,
            "restart_seeds",
            tuple(_integer("restart_seeds", value, 1) for value in seeds),
        )
        for name in ("position_tolerance", "rotation_tolerance"):
            value = getattr(self, name)
            if value is not None:
                set_(self, name, _positive(name, value))
        set_(self, "damping", _positive("damping", self.damping))
        set_(self, "rest_weight", _positive("rest_weight", self.rest_weight, allow_zero=True))
        set_(self, "solver_tolerance", _positive("solver_tolerance", self.solver_tolerance))
        if self.chunk_size is not None:
            set_(self, "chunk_size", _integer("chunk_size", self.chunk_size, 1))
        locked = self.locked_joints
        if not isinstance(locked, Mapping):
            raise ValueError(
                f"locked_joints must map joint names to values, got {type(locked).__name__}"
            )
        checked = {}
        for name, value in locked.items():
            if not isinstance(name, str):
                raise ValueError(f"locked_joints keys must be joint names (str), got {name!r}")
            checked[name] = _finite(f"locked_joints[{name!r}]", value)
        set_(self, "locked_joints", FrozenMapping(checked))
        if self.rest is not None:
            rest = _float_array("rest", self.rest)
            if rest.ndim != 1:
                raise ValueError(f"rest must be a joint vector of shape (dof,), got {rest.shape}")
            rest = rest.copy()
            rest.setflags(write=False)
            set_(self, "rest", rest)
        set_(self, "key", _key(self.key))
        if not isinstance(self.solver, str) or not self.solver:
            raise ValueError(
                f"solver must be the name of a CasADi nlpsol plugin, got {self.solver!r}"
            )
        if not isinstance(self.nlpsol_options, Mapping):
            raise ValueError(
                f"nlpsol_options must be a dict of nlpsol options, got "
                f"{type(self.nlpsol_options).__name__}"
            )
        set_(self, "nlpsol_options", FrozenMapping(self.nlpsol_options))

    def _fields(self) -> tuple[Any, ...]:
        values = []
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, jax.core.Tracer):  # a traced key: equal only to itself
                value = ("traced", id(value))
            values.append(_hashable(value))
        return tuple(values)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, IKOptions):
            return NotImplemented
        return self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def replace(self, **overrides: Any) -> "IKOptions":
        """A copy with some fields changed (validated like the constructor)."""
        return resolve(self, overrides)

    def tolerances(self, dtype: Any) -> tuple[float, float]:
        """``(position, rotation)`` tolerances, defaults filled in for ``dtype``."""
        return filled_tolerances(self.position_tolerance, self.rotation_tolerance, dtype)


def filled_tolerances(
    position: float | None, rotation: float | None, dtype: Any
) -> tuple[float, float]:
    """``(position, rotation)``, each ``None`` replaced by `DEFAULT_TOLERANCES` of ``dtype``
    (float64's for other dtypes)."""
    default = DEFAULT_TOLERANCES.get(np.dtype(dtype), DEFAULT_TOLERANCES[np.dtype(np.float64)])
    return (
        position if position is not None else default[0],
        rotation if rotation is not None else default[1],
    )


_FIELDS = {field.name for field in dataclasses.fields(IKOptions)}


def resolve(options: IKOptions | None, overrides: Mapping[str, Any]) -> IKOptions:
    """``options`` (default ``IKOptions()``) with keyword ``overrides`` applied.

    Earlier keyword names (``initial_damping``, ``tolerance``) map to their fields; an unknown
    name raises ``TypeError`` as a wrong keyword argument would.
    """
    if options is None:
        options = _DEFAULT
    elif not isinstance(options, IKOptions):
        raise TypeError(f"options must be a solvers.IKOptions, got {type(options).__name__}")
    changes = {}
    for name, value in overrides.items():
        field = LEGACY_NAMES.get(name, name)
        if field not in _FIELDS:
            raise TypeError(
                f"unknown IK option {name!r}; options are {sorted(_FIELDS)} "
                f"(and the earlier names {sorted(LEGACY_NAMES)})"
            )
        if field in changes:
            raise TypeError(f"option {field!r} given twice (as {name!r})")
        changes[field] = value
    if not changes:
        return options
    return dataclasses.replace(options, **changes)


def _integer(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


KEY_FORMS = (
    "jax.random.PRNGKey(seed) (uint32 array of shape (2,)), jax.random.key(seed) "
    "(a threefry key) or None"
)


def _key(value: Any) -> Any:
    """``value`` as a PRNG key of two ``uint32`` words (read-only NumPy when concrete, a JAX
    array when traced), or ``ValueError`` naming the forms accepted."""
    if value is None:
        return None
    if isinstance(value, jax.Array) and jax.dtypes.issubdtype(value.dtype, jax.dtypes.prng_key):
        if value.shape != ():
            raise ValueError(
                f"key must be one PRNG key ({KEY_FORMS}), got a key array of shape {value.shape}"
            )
        value = jax.random.key_data(value)
    if isinstance(value, jax.core.Tracer):
        if value.shape != (2,) or value.dtype != np.uint32:
            raise ValueError(
                f"key must be {KEY_FORMS}, got a traced {value.dtype} array of shape {value.shape}"
            )
        return value
    if isinstance(value, str | bytes) or isinstance(value, bool | float | complex):
        raise ValueError(f"key must be {KEY_FORMS}, got {value!r}")
    try:
        array = np.asarray(value)
    except Exception:
        raise ValueError(f"key must be {KEY_FORMS}, got {type(value).__name__}") from None
    if array.dtype.kind not in "iu" or array.shape != (2,):
        raise ValueError(
            f"key must be {KEY_FORMS}, got {type(value).__name__} of dtype {array.dtype} and "
            f"shape {array.shape}"
        )
    if np.any(array < 0) or np.any(array > np.iinfo(np.uint32).max):
        raise ValueError(f"key must hold two uint32 words (0 .. 2**32 - 1), got {array.tolist()}")
    key = array.astype(np.uint32)
    key.setflags(write=False)
    return key


def _finite(name: str, value: Any) -> float:
    if isinstance(value, jax.core.Tracer):
        raise ValueError(
            f"{name} must be a concrete real number (options are read on the host), got a "
            "traced value; pass a Python or NumPy number"
        )
    if isinstance(value, np.ndarray | jax.Array) and value.ndim == 0:
        if value.dtype.kind not in "fiu" or value.dtype == np.bool_:
            raise ValueError(f"{name} must be a finite real number, got {value!r}")
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    if not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return float(value)


def _positive(name: str, value: Any, allow_zero: bool = False) -> float:
    number = _finite(name, value)
    if number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {value!r}")
    return number


def _float_array(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite float64 NumPy array, or ``ValueError`` saying what is wrong."""
    try:
        array = np.asarray(value)
    except Exception as error:  # e.g. a ragged list
        raise ValueError(f"{name} must be an array of joint values: {error}") from None
    if array.dtype.kind not in "fiu" or array.dtype == np.bool_:
        raise ValueError(
            f"{name} must be an array of real joint values (radians / metres), got "
            f"{type(value).__name__} of dtype {array.dtype}; pass e.g. np.zeros(dof)"
        )
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got non-finite values")
    return array


_DEFAULT = IKOptions()
