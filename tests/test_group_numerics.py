"""Numerics: NaN-free values and gradients at the identity and at the half turn, the exact
small-angle series against float64, float32 kept float32 under x64.

The grid, samplers and fixtures are shared through ``lie_cases.py`` (see its docstring).
"""

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _tolerances import Tolerance, tolerance
from hypothesis import given, settings
from hypothesis import strategies as st
from lie_cases import (
    FLAT_BATCH,
    JAC_KINDS,
    _assert_finite_tree,
    assert_close,
    eye_batch,
    np64,
)

import geosem_jax as gs
from geosem_jax._backend import backend_for
from geosem_jax._numerics import (
    SERIES_THRESHOLD_SQ,
    alternating_series,
    horner,
    safe_norm,
    sum_of_products,
    threshold_sq,
)
from geosem_jax._se3 import coefficient_q2, coefficient_q3
from geosem_jax._so3 import coefficient_a, coefficient_b, coefficient_c

# ---------------------------------------------------------------------------------------------
# Edge cases: NaN-free values and gradients, the small-angle series
# ---------------------------------------------------------------------------------------------

EDGE_AXES = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, 1, 0], [0.3, -0.2, 0.9]], float
)
EDGE_AXES /= np.linalg.norm(EDGE_AXES, axis=-1, keepdims=True)
"""The coordinate axes, diagonals (ties between the pivots of ``from_matrix``), a generic one."""
EDGE_ANGLES = {
    "identity": np.zeros(6),
    "near_identity": np.array([1e-12, 1e-9, 1e-7, 1e-6, 1e-4, 1e-3]),
    "pi": np.full(6, np.pi),
    "near_pi": np.pi - np.array([1e-9, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3]),
}
"""One angle per edge axis: each point is a batch of ``FLAT_BATCH`` rows."""
EDGE_TRANSLATION = np.array([0.3, -0.5, 0.7])


def edge_tangents(group: Any, point: str, dtype: Any) -> jax.Array:
    """The tangents of an edge point, one row per edge axis, shape ``(*FLAT_BATCH, n)``."""
    omega = EDGE_AXES * EDGE_ANGLES[point][:, None]
    if group is gs.SE3:
        omega = np.concatenate([np.tile(EDGE_TRANSLATION, (len(omega), 1)), omega], axis=-1)
    return jnp.asarray(omega.reshape(*FLAT_BATCH, group.tangent_dim), dtype)


def _weights(shape: tuple[int, ...], dtype: Any) -> jax.Array:
    """Distinct weights in ``[0.5, 1.5]``, so that no symmetry cancels a gradient."""
    return jnp.asarray(np.linspace(0.5, 1.5, math.prod(shape)).reshape(shape), dtype)


@functools.partial(jax.jit, static_argnums=0)
def _edge_gradients(group: Any, xi: jax.Array, x: Any, m: jax.Array) -> dict[str, Any]:
    """``jax.grad`` of ``sum(weights * f(input))`` for exp, log, as_matrix and from_matrix.

    Jitted: one compilation per group and dtype serves every edge point (eager reverse mode
    would compile its many transposed primitives one by one).
    """
    dtype = xi.dtype
    maps: dict[str, tuple[Callable[[Any], jax.Array], Any]] = {
        "exp": (lambda t: group.exp(t).parameters(), xi),
        "log": (lambda y: y.log(), x),
        "as_matrix": (lambda y: y.as_matrix(), x),
        "from_matrix": (lambda a: group.from_matrix(a).parameters(), m),
        "from_matrix.log": (lambda a: group.from_matrix(a).log(), m),
        "log(exp)": (lambda t: group.exp(t).log(), xi),
    }
    out = {}
    for name, (f, arg) in maps.items():
        w = _weights(jax.eval_shape(f, arg).shape, dtype)
        out[name] = jax.grad(lambda a, f=f, w=w: jnp.sum(w * f(a)))(arg)
    return out


@pytest.mark.parametrize("point", list(EDGE_ANGLES))
def test_nan_free_values_and_gradients(group: Any, point: str, dtype: Any, tol: Tolerance) -> None:
    xi = edge_tangents(group, point, dtype)
    x = group.exp(xi)
    m = x.as_matrix()
    if point == "pi":
        # The exact half-turn matrices 2 a a^T - I, not the rounded exp(pi a).
        half_turns = 2.0 * EDGE_AXES[:, :, None] * EDGE_AXES[:, None, :] - np.eye(3)
        m = np64(m)
        m[..., :3, :3] = half_turns.reshape(*FLAT_BATCH, 3, 3)
        m = jnp.asarray(m, dtype)
    from_m = group.from_matrix(m)
    values = {
        "exp": x.parameters(),
        "log": x.log(),
        "as_matrix": m,
        "from_matrix": from_m.parameters(),
        "from_matrix.log": from_m.log(),
        "adjoint": x.adjoint(),
        **{kind: getattr(group, kind)(xi) for kind in JAC_KINDS},
    }
    for name, value in values.items():
        _assert_finite_tree(value, f"{group.__name__}.{name} at {point}")
    gradients = _edge_gradients(group, xi, x, m)
    for name, gradient in gradients.items():
        _assert_finite_tree(gradient, f"gradient of {group.__name__}.{name} at {point}")
    if point in ("identity", "near_identity"):
        # d log(exp(xi)) / d xi = I, so the gradient of w . log(exp(xi)) is w.
        assert_close(gradients["log(exp)"], _weights(xi.shape, dtype), tol.jacobian)
    if point == "identity":
        assert_close(np64(x.as_matrix())[..., :3, :3], eye_batch(3, FLAT_BATCH), 0.0)
        assert_close(values["log"], xi, 0.0)
    if point == "pi":
        # The half turn about a is the quaternion +-(0, a); its log has angle pi along +-a.
        q = np64(values["from_matrix"]).reshape(-1, group.parameters_dim)[:, :4]
        q *= np.where((q[:, 1:] * EDGE_AXES).sum(-1, keepdims=True) < 0, -1.0, 1.0)
        assert_close(q, np.concatenate([np.zeros((len(q), 1)), EDGE_AXES], axis=-1), tol.value)
        omega = np64(values["from_matrix.log"]).reshape(-1, group.tangent_dim)[:, -3:]
        assert_close(np.abs((omega * EDGE_AXES).sum(-1)), np.full(len(omega), np.pi), tol.value)


def _closed_form_translation(theta: float, direction: np.ndarray) -> np.ndarray:
    """``V(omega) @ (1, 0, 0)`` for ``omega = theta * direction``, cancellation-free, float64.

    ``V = I + (1 - cos t)/t² K + (t - sin t)/t³ K²`` with ``K = hat(omega)``, through
    ``(1 - cos t)/t² = sinc(t/2)²/2`` and the series of ``(t - sin t)/t³`` below ``t = 1e-2``.
    """
    v = np.array([1.0, 0.0, 0.0])
    k = theta * np.cross(direction, v)
    kk = theta * np.cross(direction, k)
    a = 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2  # np.sinc(x) is sin(pi x) / (pi x)
    t2 = theta * theta
    b = 1 / 6 - t2 / 120 + t2 * t2 / 5040 if theta < 1e-2 else (theta - np.sin(theta)) / theta**3
    return v + a * k + b * kk


_THRESHOLDS = {
    np.dtype(dt).name: float(np.sqrt(SERIES_THRESHOLD_SQ[np.dtype(dt)]))
    for dt in (np.float32, np.float64)
}
SMALL_ANGLES = {
    **{f"{t:g}": t for t in (1e-9, 1e-6, 1e-4, 1e-3, 1e-2)},
    **{
        f"{name}-threshold{f - 1:+g}": t * f
        for name, t in _THRESHOLDS.items()
        for f in (1 - 1e-3, 1 - 1e-6, 1 + 1e-6, 1 + 1e-3)
    },
}
"""Tiny angles, and angles just below/above each dtype's series threshold (from the library)."""


@pytest.mark.parametrize("theta", list(SMALL_ANGLES.values()), ids=list(SMALL_ANGLES))
@pytest.mark.parametrize("direction", ["z", "oblique"])
def test_se3_exp_small_angle_translation(theta: float, direction: str, x64: None) -> None:
    """Regression: SE3.exp((v=(1,0,0), omega)) translates by V v, not R v nor v, in float32
    as in float64, on both sides of the series threshold of either dtype."""
    d = np.array([0.0, 0.0, 1.0]) if direction == "z" else np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    xi = np.concatenate([[1.0, 0.0, 0.0], theta * d])
    t64 = np64(gs.SE3.exp(jnp.asarray(xi, jnp.float64)).translation())
    x32 = gs.SE3.exp(jnp.asarray(xi, jnp.float32))
    assert x32.dtype == jnp.float32
    t32 = np64(x32.translation())
    expected = _closed_form_translation(theta, d)
    tiny = np.finfo(np.float32).tiny  # Zero components must come out zero.
    err64 = np.abs(t64 - expected) / np.maximum(np.abs(expected), tiny)
    err32 = np.abs(t32 - t64) / np.maximum(np.abs(t64), tiny)
    assert err64.max() <= tolerance(np.float64).series, (t64, expected)
    assert err32.max() <= tolerance(np.float32).series, (t32, t64)
    if direction == "z":
        # The tell-tale of a V = R shortcut: here t_y = (1 - cos t)/t ~ t/2, where R v has sin t.
        y = 2.0 * np.sin(theta / 2) ** 2 / theta
        assert abs(t32[1] - y) <= tolerance(np.float32).series * y, (t32, y, np.sin(theta))


@pytest.mark.parametrize("theta", list(SMALL_ANGLES.values()), ids=list(SMALL_ANGLES))
def test_small_angle_float32_matches_float64(group: Any, theta: float, x64: None) -> None:
    """exp, log and the four Jacobians agree across dtypes around the series thresholds."""
    direction = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    xi = (
        theta * direction
        if group is gs.SO3
        else np.concatenate([[0.4, -0.3, 0.8], theta * direction])
    )
    f32, f64 = tolerance(np.float32), tolerance(np.float64)
    for kind in ("exp", *JAC_KINDS):
        if kind == "exp":
            r32, r64 = (
                group.exp(jnp.asarray(xi, dt)).parameters() for dt in (jnp.float32, jnp.float64)
            )
            tol = f32.series
        else:
            r32, r64 = (
                getattr(group, kind)(jnp.asarray(xi, dt)) for dt in (jnp.float32, jnp.float64)
            )
            tol = f32.value  # A dozen float32 products and sums.
        assert r32.dtype == jnp.float32
        try:
            assert_close(np64(r32), r64, tol)
        except AssertionError as error:
            raise AssertionError(
                f"{group.__name__}.{kind} float32 != float64 at {theta}"
            ) from error
    log32 = np64(group.exp(jnp.asarray(xi, jnp.float32)).log())
    log64 = np64(group.exp(jnp.asarray(xi, jnp.float64)).log())
    assert_close(log64, xi, f64.series)
    assert np.abs(log32 - xi).max() <= f32.series * np.abs(xi).max(), log32 - xi


_COEFFICIENTS: dict[str, tuple[Callable[..., Any], Callable[[np.ndarray], np.ndarray]]] = {
    "a": (coefficient_a, lambda t: (1.0 - np.cos(t)) / t**2),
    "b": (coefficient_b, lambda t: (t - np.sin(t)) / t**3),
    "c": (coefficient_c, lambda t: (1.0 - 0.5 * t / np.tan(0.5 * t)) / t**2),
    "q2": (coefficient_q2, lambda t: (t**2 + 2.0 * np.cos(t) - 2.0) / (2.0 * t**4)),
    "q3": (coefficient_q3, lambda t: (2.0 * t - 3.0 * np.sin(t) + t * np.cos(t)) / (2.0 * t**5)),
}
"""Each series coefficient of the kernels and its exact formula, written here in NumPy."""
FIXED_THETA_SQ = np.array([0.3, 0.5, 1.0, 1.9, 2.1, 3.0, 5.0])
"""Fixed ``t**2`` on both sides of the float32 threshold, *not* derived from it: in float32
the exact formulas of ``c``, ``q2`` and ``q3`` lose up to 3e-5 relative to cancellation
below ``t**2 = 1``, so a threshold moved down (2.0 -> 0.2) shows up here."""


@pytest.mark.parametrize("name", list(_COEFFICIENTS))
def test_series_coefficients_float32_at_fixed_arguments(name: str) -> None:
    """Each coefficient in float32 matches its exact formula in float64 to ``series``
    (relative) at fixed ``t**2`` below and above the float32 series threshold."""
    ours, exact = _COEFFICIENTS[name]
    ops = backend_for(jnp.zeros(()))
    got = np64(ours(ops, jnp.asarray(FIXED_THETA_SQ, jnp.float32)))
    expected = exact(np.sqrt(FIXED_THETA_SQ))
    error = np.abs(got - expected) / np.abs(expected)
    assert error.max() <= tolerance(np.float32).series, dict(
        zip(FIXED_THETA_SQ, error, strict=True)
    )


# ---------------------------------------------------------------------------------------------
# Constant-aware arithmetic of the kernels (_numerics.sum_of_products, horner, series)
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Counted:
    """A number that counts the arithmetic done to build it (a stand-in for a traced array)."""

    value: float
    mul: int = 0
    add: int = 0
    neg: int = 0

    def _join(self, other: Any, value: float, op: str) -> "Counted":
        o = other if isinstance(other, Counted) else Counted(float(other))
        counts = {k: getattr(self, k) + getattr(o, k) for k in ("mul", "add", "neg")}
        counts[op] += 1
        return Counted(value, **counts)

    def __mul__(self, other: Any) -> "Counted":
        return self._join(other, self.value * float(getattr(other, "value", other)), "mul")

    __rmul__ = __mul__

    def __add__(self, other: Any) -> "Counted":
        return self._join(other, self.value + float(getattr(other, "value", other)), "add")

    __radd__ = __add__

    def __sub__(self, other: Any) -> "Counted":
        return self._join(other, self.value - float(getattr(other, "value", other)), "add")

    def __rsub__(self, other: Any) -> "Counted":
        return self._join(other, float(getattr(other, "value", other)) - self.value, "add")

    def __neg__(self) -> "Counted":
        return Counted(-self.value, self.mul, self.add, self.neg + 1)


_CONSTANTS = [0.0, 1.0, -1.0, 2.5, -0.5, 3.0]
TERM = st.lists(st.one_of(st.sampled_from(_CONSTANTS), st.integers(0, 3)), min_size=1, max_size=4)
"""A term of ``sum_of_products``: Python-float constants and indices of array factors."""


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.lists(TERM, min_size=1, max_size=5))
def test_sum_of_products_is_the_sum_with_the_constants_folded(terms: list[list[Any]]) -> None:
    """``sum_of_products`` equals the plain sum of products, does one multiplication per
    array factor beyond the first (plus one for a coefficient other than +-1), one addition
    between non-zero terms (and the constant, if non-zero), a negation only when every term
    is negative and there is no constant, and gives a Python float when no array is left."""
    _check_sum_of_products(terms)


@pytest.mark.parametrize(
    "terms",
    [
        [[2.5], [-1.0, 0]],  # only negative terms and a constant: the constant starts
        [[-1.0, 0], [-0.5, 1, 2]],  # only negative terms: one negation
        [[0.0, 1], [3.0], [1.0, 2]],  # a zero term dropped
    ],
)
def test_sum_of_products_edge_cases(terms: list[list[Any]]) -> None:
    _check_sum_of_products(terms)


def _check_sum_of_products(terms: list[list[Any]]) -> None:
    xs = [Counted(v) for v in (0.7, -1.3, 2.1, 0.4)]
    factors = [tuple(xs[f] if isinstance(f, int) else f for f in term) for term in terms]
    got = sum_of_products(*factors)
    expected = sum(math.prod(getattr(f, "value", f) for f in t) for t in factors)
    coefficients = [math.prod(f for f in t if isinstance(f, float)) for t in factors]
    arrays = [sum(isinstance(f, Counted) for f in t) for t in factors]
    live = [(c, n) for c, n in zip(coefficients, arrays, strict=True) if c != 0.0 and n > 0]
    constant = sum(c for c, n in zip(coefficients, arrays, strict=True) if n == 0)
    if not live:
        assert isinstance(got, float) and got == pytest.approx(expected, abs=1e-12)
        return
    assert isinstance(got, Counted)
    assert got.value == pytest.approx(expected, abs=1e-12)
    assert got.mul == sum(n - 1 + (abs(c) != 1.0) for c, n in live)
    assert got.add == len(live) - 1 + (constant != 0.0)
    assert got.neg == int(all(c < 0.0 for c, _ in live) and constant == 0.0)


@pytest.mark.parametrize("name", list(_COEFFICIENTS))
def test_series_coefficients_float32_under_x64(name: str, x64: None) -> None:
    """With x64 on, a float32 ``t**2`` still gets the float32 threshold (from its own dtype,
    not the default one): the same accuracy as without x64."""
    ours, exact = _COEFFICIENTS[name]
    ops = backend_for(jnp.zeros(()))
    got = ours(ops, jnp.asarray(FIXED_THETA_SQ, jnp.float32))
    assert got.dtype == jnp.float32
    expected = exact(np.sqrt(FIXED_THETA_SQ))
    error = np.abs(np64(got) - expected) / np.abs(expected)
    assert error.max() <= tolerance(np.float32).series, dict(
        zip(FIXED_THETA_SQ, error, strict=True)
    )


def test_threshold_of_each_dtype() -> None:
    """float32 and float64 have their own thresholds; any other dtype (which the groups
    refuse, but a kernel may be handed) the conservative float64 one."""
    ops = backend_for(jnp.zeros(()))
    for dtype, expected in ((np.float32, 2.0), (np.float16, 0.05)):
        assert threshold_sq(ops, np.zeros((), dtype)) == expected


@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["float32", "float64"])
def test_safe_norm_is_exact_where_the_square_overflows(dtype: Any, x64: None) -> None:
    """``|v|`` from ``v . v``: the plain root, the safe ``1`` in the series region, and the
    exact norm where ``v . v`` overflows (entries up to the largest finite value), in each
    dtype (float32 kept float32 under x64); a CasADi vector gets the plain root."""
    big = float(np.finfo(dtype).max) / 2
    rows = np.array([[3.0, 4.0, 0.0], [1e-3, 0.0, 0.0], [big, big, 0.0], [0.0, 0.0, -big]])
    v = [jnp.asarray(rows[:, k], dtype) for k in range(3)]
    v_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    small = jnp.asarray([False, True, False, False])
    got = safe_norm(backend_for(v_sq), v, v_sq, small)
    assert got.dtype == dtype
    expected = np.array([5.0, 1.0, big * np.sqrt(2.0), big])
    np.testing.assert_allclose(np64(got), expected, rtol=tolerance(dtype).value)
    casadi = pytest.importorskip("casadi")
    w = [casadi.DM(3.0), casadi.DM(4.0), casadi.DM(0.0)]
    ops = backend_for(w[0])
    assert float(safe_norm(ops, w, w[0] * w[0] + w[1] * w[1], casadi.DM(0.0))) == 5.0


def test_series_coefficients_past_the_int64_factorials() -> None:
    """Factorials beyond the int64 range (21! > 2**63) are computed in floating point."""
    got = alternating_series(21, terms=2)
    expected = [1 / math.factorial(21), -1 / math.factorial(23)]
    assert got == pytest.approx(expected, rel=1e-14, abs=0.0)


def test_horner_and_the_alternating_series() -> None:
    """``horner`` is ``sum(c_k x**k)``; ``alternating_series(d, sign)`` is
    ``sign (-1)**k / (2k + d)!``, whose Horner sum in ``t**2`` is ``(t - sin t) / t**3`` for
    ``d = 3`` (and ``(1 - cos t) / t**2`` for ``d = 2``) to the truncation error."""
    coefficients = [0.5, -2.0, 3.0, 0.25]
    for x in (0.0, 0.3, -1.7):
        assert horner(x, coefficients) == pytest.approx(
            sum(c * x**k for k, c in enumerate(coefficients)), rel=1e-15
        )
    assert alternating_series(3, terms=3) == [1 / 6, -1 / 120, 1 / 5040]
    assert alternating_series(0, sign=-1, terms=3) == [-1.0, 0.5, -1 / 24]
    assert len(alternating_series(1)) == 7
    t = 0.4
    assert horner(t * t, alternating_series(3)) == pytest.approx((t - np.sin(t)) / t**3, rel=1e-14)
    assert horner(t * t, alternating_series(2)) == pytest.approx((1 - np.cos(t)) / t**2, rel=1e-14)


# ---------------------------------------------------------------------------------------------
# dtypes under x64
# ---------------------------------------------------------------------------------------------


def _float32_constructions() -> dict[str, Callable[[], Any]]:
    f = np.float32
    q = np.array([1.0, 0.0, 0.0, 0.0], f)
    t = np.array([0.1, 0.2, 0.3], f)
    w = np.array([0.3, -0.2, 0.1], f)
    angle = np.float32(0.4)
    return {
        "SO3.identity": lambda: gs.SO3.identity((2,), dtype=f),
        "SE3.identity": lambda: gs.SE3.identity((2,), dtype=f),
        "SO3.exp": lambda: gs.SO3.exp(w),
        "SE3.exp": lambda: gs.SE3.exp(np.concatenate([t, w])),
        "SO3.from_matrix": lambda: gs.SO3.from_matrix(np.eye(3, dtype=f)),
        "SE3.from_matrix": lambda: gs.SE3.from_matrix(np.eye(4, dtype=f)),
        "SO3.from_quaternion_wxyz": lambda: gs.SO3.from_quaternion_wxyz(q),
        "SO3.from_quaternion_xyzw": lambda: gs.SO3.from_quaternion_xyzw(q),
        "SE3.from_quaternion_wxyz": lambda: gs.SE3.from_quaternion_wxyz(q, t),
        "SO3.from_rpy": lambda: gs.SO3.from_rpy(angle, angle, angle),
        "SE3.from_euler_zyx": lambda: gs.SE3.from_euler_zyx(angle, angle, angle, t),
        "SO3.from_axis_angle": lambda: gs.SO3.from_axis_angle(w, angle),
        "SE3.from_rotation_translation": lambda: gs.SE3.from_rotation_translation(gs.SO3.exp(w), t),
        "SE3.from_parameters": lambda: gs.SE3.from_parameters(np.concatenate([q, t])),
        "SE3.from_translation": lambda: gs.SE3.from_translation(t),
        "SO3.sample_uniform": lambda: gs.SO3.sample_uniform(jax.random.key(0), (), f),
        "SE3.sample_uniform": lambda: gs.SE3.sample_uniform(jax.random.key(0), (), f),
    }


@pytest.mark.parametrize("name", list(_float32_constructions()))
def test_float32_stays_float32_under_x64(name: str, x64: None) -> None:
    """With x64 on, float32 inputs give float32 elements, every component of them."""
    x = _float32_constructions()[name]()
    dtypes = sorted({str(jnp.result_type(c)) for c in jax.tree_util.tree_leaves(x)})
    assert dtypes == ["float32"], f"{name} of float32 inputs has components of dtypes {dtypes}"
    assert x.as_matrix().dtype == jnp.float32


def test_coefficient_c_takes_cot_half_from_the_caller(x64: None) -> None:
    """Given ``cot(t/2)`` (SE3's log has it from the quaternion) ``coefficient_c`` uses it
    instead of ``cos/sin``: the result is ``(1 - (t/2) * cot_half) / t**2`` with the value
    passed, which here is deliberately not ``cot(t/2)``."""
    theta_sq, cot_half = jnp.asarray(1.5), jnp.asarray(0.25)
    ops = backend_for(theta_sq)
    expected = (1.0 - 0.5 * math.sqrt(1.5) * 0.25) / 1.5
    got = float(coefficient_c(ops, theta_sq, cot_half))
    assert got == pytest.approx(expected, rel=tolerance(np.float64).value)


@pytest.mark.parametrize("fraction", [0.5, 0.99])
def test_so3_log_series_is_exact_up_to_its_threshold(fraction: float, x64: None) -> None:
    """Below ``|xyz|**2 = _LOG_SERIES_THRESHOLD_SQ`` the log factor is the series
    ``2/w (1 - r²/3 + r⁴/5)`` in ``r² = |xyz|²/w²``: relative to the float64 closed form
    ``2 atan2(n, w) / n`` it is exact to the series tolerance up to the threshold."""
    from geosem_jax._so3 import _LOG_SERIES_THRESHOLD_SQ

    n_sq = fraction * _LOG_SERIES_THRESHOLD_SQ
    direction = np.array([2.0, -1.0, 2.0]) / 3.0
    xyz = math.sqrt(n_sq) * direction
    w = math.sqrt(1.0 - n_sq)
    omega = np64(gs.SO3.from_quaternion_wxyz(jnp.asarray([w, *xyz])).log())
    expected = 2.0 * math.atan2(math.sqrt(n_sq), w) / math.sqrt(n_sq) * xyz
    relative = np.abs(omega - expected).max() / np.abs(expected).max()
    assert relative <= tolerance(np.float64).series, (omega, expected)


def test_exp_exactly_at_the_float32_series_threshold(x64: None) -> None:
    """``omega = (1, 1, 0)`` has ``|omega|**2 = 2`` exactly, float32's series threshold, where
    exp switches to the closed form: SO3.exp is scipy's rotation and SE3.exp translates
    ``(1, 0, 0)`` by the float64 closed form of ``V``, in float32."""
    from scipy.spatial.transform import Rotation

    omega = np.array([1.0, 1.0, 0.0])
    assert float(np.dot(omega, omega)) == SERIES_THRESHOLD_SQ[np.dtype(np.float32)]
    tol = tolerance(np.float32).value
    rotation = gs.SO3.exp(jnp.asarray(omega, jnp.float32)).as_matrix()
    assert_close(np64(rotation), Rotation.from_rotvec(omega).as_matrix(), tol)
    theta = math.sqrt(2.0)
    motion = gs.SE3.exp(jnp.asarray([1.0, 0.0, 0.0, *omega], jnp.float32))
    expected = _closed_form_translation(theta, omega / theta)
    assert_close(np64(motion.translation()), expected, tol)
