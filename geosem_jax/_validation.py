"""Input validation of array arguments, written once for every constructor and operation.

What is checked, and when:

- **while tracing** (always, also under ``jit``/``vmap``/``eval_shape``): the trailing shape
  and the dtype — real floating ``float32``/``float64`` (integers and booleans are cast to
  JAX's default float; complex, half precision, strings and objects raise ``TypeError``);
- **eagerly, on concrete values**: the values — finiteness, and the per-constructor rules
  (rotation matrices, unit quaternions, homogeneous bottom rows, non-zero axes) —
  raising ``ValueError``;
- **inside ``jit``/``vmap``** the values are tracers and cannot be inspected: by default they
  are *not* checked (the compiled kernel carries no checks). Opt in with
  ``gs.value_checks(True)`` under ``jax.experimental.checkify.checkify``, or with
  [`checkify`][], which does both: every value rule then becomes a ``checkify`` check.
  The setting is part of JAX's jit cache key, so a function traced without checks is traced
  again with them.
"""

import contextlib
import functools
from collections.abc import Callable, Iterator
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.experimental import checkify as _checkify

from geosem_jax._backend import is_concrete

SUPPORTED_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
"""The floating dtypes the kernels and their tolerances are defined for."""

_VALUE_CHECKS = jax.make_user_context(default_value=False)


@contextlib.contextmanager
def value_checks(enabled: bool = True) -> Iterator[None]:
    """Check argument values inside ``jit``/``vmap`` too (``checkify`` checks), in this context.

    The rules are the eager ones (finiteness, rotation matrices, unit quaternions, bottom rows,
    non-zero axes). A staged check needs ``jax.experimental.checkify.checkify`` around the
    jitted function (``err, out = checkify.checkify(jax.jit(f))(x); err.throw()``); see
    [`checkify`][]. The setting enters JAX's jit cache key; it is thread-local.
    """
    if not isinstance(enabled, bool):
        raise TypeError(f"value_checks takes True or False, got {enabled!r}")
    with _VALUE_CHECKS(enabled):
        yield


def value_checks_enabled() -> bool:
    """Whether [`value_checks`][] is on in this context."""
    return bool(_VALUE_CHECKS.value)


def checkify(fn: Callable[..., Any]) -> Callable[..., tuple[Any, Any]]:
    """``fn`` with its argument value checks staged: returns ``(error, out)``.

    ``err, T = jax.jit(gs.checkify(gs.SE3.from_matrix))(m); err.throw()`` raises
    ``jax.experimental.checkify.JaxRuntimeError`` naming the violated rule. The same as
    ``jax.experimental.checkify.checkify(fn, errors=checkify.user_checks)`` traced under
    ``gs.value_checks(True)``.
    """
    checked = _checkify.checkify(fn, errors=_checkify.user_checks)

    @functools.wraps(fn)
    def with_value_checks(*args: Any, **kwargs: Any) -> tuple[Any, Any]:
        with value_checks(True):
            return checked(*args, **kwargs)

    return with_value_checks


def require(
    value: Any,
    bad: Callable[[Any, Any], Any],
    rule: str,
    details: Callable[[np.ndarray], str] | None = None,
) -> None:
    """Raise ``ValueError(rule + details)`` where ``bad(xp, value)`` holds anywhere.

    ``bad`` is written once against the array namespace ``xp``: NumPy for concrete values
    (checked now), ``jax.numpy`` for traced ones when [`value_checks`][] is on (a staged
    ``checkify`` check); otherwise traced values pass.
    """
    if is_concrete(value):
        array = np.asarray(value)
        if np.any(bad(np, array)):
            raise ValueError(rule if details is None else f"{rule}, {details(array)}")
    elif isinstance(value, jax.core.Tracer) and value_checks_enabled():
        _checkify.check(~jnp.any(bad(jnp, value)), f"{rule} (gs.value_checks)")


def check_finite(name: str, value: Any) -> None:
    """Raise ``ValueError`` if ``value`` holds NaN or infinity (see [`require`][])."""
    require(
        value,
        lambda xp, a: ~xp.isfinite(a),
        f"{name} must be finite",
        lambda a: f"got non-finite values in {a!r}",
    )


def check_trailing_shape(name: str, value: Any, trailing: tuple[int, ...]) -> None:
    """Raise ``ValueError`` unless ``value.shape`` ends with ``trailing``."""
    shape = tuple(np.shape(value))
    if len(shape) < len(trailing) or shape[len(shape) - len(trailing) :] != trailing:
        expected = "(*batch, " + ", ".join(map(str, trailing)) + ")"
        raise ValueError(f"{name} must have shape {expected}, got shape {shape}")


def check_dtype(name: str, dtype: Any) -> np.dtype:
    """The dtype an argument of ``dtype`` is computed in: itself if float32/float64,
    JAX's default float for integers and booleans; anything else raises ``TypeError``."""
    dtype = np.dtype(dtype)
    if dtype in SUPPORTED_DTYPES:
        return dtype
    if np.issubdtype(dtype, np.integer) or dtype == np.bool_:
        return _default_float()
    supported = " or ".join(d.name for d in SUPPORTED_DTYPES)
    if np.issubdtype(dtype, np.complexfloating):
        raise TypeError(
            f"{name} must be real ({supported}), got complex dtype {dtype.name}; "
            f"pass the real part (x.real) if that is what you mean"
        )
    raise TypeError(f"{name} must be a real floating-point array ({supported}), got dtype {dtype}")


def _default_float() -> np.dtype:
    return np.dtype(jnp.result_type(float))


def _exact_integers(name: str, values: np.ndarray, target: np.dtype) -> np.ndarray:
    """``values`` (an integer array) converted to ``target``, or ``ValueError`` where a value
    is not exactly representable there (JAX would wrap it past int32 or round it)."""
    converted = values.astype(target)
    mantissa = np.finfo(target).nmant + 1
    large = np.abs(values.astype(np.float64)) >= 2.0**mantissa
    if np.any(large):
        wide = values[large].astype(object)
        back = converted[large].astype(object)
        inexact = [int(a) for a, b in zip(wide.ravel(), back.ravel(), strict=True) if int(b) != a]
        if inexact:
            raise ValueError(
                f"{name} holds the integer {inexact[0]}, which {target.name} cannot represent "
                f"exactly (integers beyond ±2**{mantissa}); pass floating-point values (or "
                "enable jax_enable_x64 for float64)"
            )
    return converted


def host_exact(name: str, value: Any) -> Any:
    """``value`` with host integers converted exactly to JAX's default float (issue 28.7).

    JAX converts a NumPy ``int64`` array to ``int32`` by wrapping (``3_000_000_000`` becomes
    ``-1294967296``) and rounds integers beyond the float mantissa; here a host integer array
    (or Python int, or a list of them) is converted on the host and refused with
    ``ValueError`` if a value is not exactly representable. Other values pass unchanged,
    except that Python/NumPy scalars and sequences become NumPy arrays; concrete JAX integer
    arrays are checked the same way.
    """
    if isinstance(value, jax.core.Tracer) or isinstance(value, jax.ShapeDtypeStruct):
        return value
    if isinstance(value, jax.Array):
        if value.dtype == jnp.bool_ or not jnp.issubdtype(value.dtype, jnp.integer):
            return value
        if not value.is_fully_addressable:
            return value
        return _exact_integers(name, np.asarray(value), _default_float())
    if isinstance(value, bool | np.bool_) or value is None:
        return value
    if isinstance(value, int) and -(2**24) < value < 2**24:
        return value  # the common small Python int: exact in every float
    if not isinstance(value, np.ndarray | np.generic | int | list | tuple):
        return value
    try:
        host = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        return value
    if host.dtype == object:
        if any(isinstance(v, int) and not isinstance(v, bool) for v in host.ravel()):
            raise ValueError(
                f"{name} holds an integer too large for a fixed-width integer array; pass "
                "floating-point values"
            )
        return value
    if np.issubdtype(host.dtype, np.integer):
        return _exact_integers(name, host, _default_float())
    return host


def real_array(
    name: str, value: Any, trailing: tuple[int, ...] | None = None, *, finite: bool = True
) -> Any:
    """``value`` as a real floating JAX array, validated (see the module docstring).

    ``trailing``: the required trailing shape (``(3,)``, ``(4, 4)``), or ``None`` for any
    shape; ``finite``: refuse NaN and infinity in concrete values. A ``jax.ShapeDtypeStruct``
    is checked (shape, dtype) and returned as it is; tracers pass the value checks.
    """
    if isinstance(value, jax.ShapeDtypeStruct):
        dtype = check_dtype(name, value.dtype)
        if trailing is not None:
            check_trailing_shape(name, value, trailing)
        return jax.ShapeDtypeStruct(value.shape, dtype, sharding=value.sharding)
    value = host_exact(name, value)
    try:
        array = jnp.asarray(value)
    except OverflowError:
        raise ValueError(f"{name} holds a number too large for a float array") from None
    except (TypeError, ValueError) as error:
        if isinstance(value, jax.core.Tracer):
            raise
        raise TypeError(
            f"{name} must be a real floating-point array, got {type(value).__name__}: {error}"
        ) from None
    dtype = check_dtype(name, array.dtype)
    if dtype != array.dtype:
        array = array.astype(dtype)
    if trailing is not None:
        check_trailing_shape(name, array, trailing)
    if finite:
        check_finite(name, array)
    return array


def check_index(batch_axes: tuple[int, ...], index: Any, what: str) -> None:
    """Raise ``IndexError`` where a concrete ``index`` is out of range for ``batch_axes``
    (JAX would clamp it silently); traced indices pass."""
    parts = index if isinstance(index, tuple) else (index,)
    if any(isinstance(part, jax.core.Tracer) for part in parts):
        return
    parts = tuple(np.asarray(p) if isinstance(p, jax.Array) else p for p in parts)
    try:
        np.broadcast_to(np.empty((), np.int8), batch_axes)[parts]
    except IndexError as error:
        raise IndexError(
            f"index {index!r} is out of range for a {what} with batch axes {batch_axes}: {error}"
        ) from None
