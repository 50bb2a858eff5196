"""Block-banded symmetric positive definite solves: the normal equations of trajectories.

Part of the least-squares core (the `solvers._lm` loop calls it through the trajectory's
``solve``). A trajectory of ``T`` steps of ``n`` joints has normal equations ``H dx = g``
whose ``n x n`` blocks ``H[t, s]`` vanish for ``|t - s| > p`` (finite differences over ``p +
1`` steps: ``p = 3`` with jerk): per-step terms (targets, collisions) fill the diagonal
blocks, the finite differences the off-diagonal ones — diagonal matrices, since they act on
each joint alone. `solve` factors ``H = L Lᵀ`` block by block (``L`` has the same band; the
blocks ``L[t, t-k]`` fill in) in one ``lax.scan`` over the steps and substitutes back in
another: ``O(T p² n³)`` work instead of the dense ``O(T³ n³)``.

Internal API:

- `solve` ``(diagonal, off_diagonal, rhs)``: ``diagonal`` ``(B, T, n, n)`` the blocks
  ``H[t, t]``, ``off_diagonal`` ``(B, T, p, n)`` the diagonals of ``H[t, t-k-1]`` (zero where
  ``t - k - 1 < 0``), ``rhs`` ``(B, T, n)``, optionally ``first`` ``(B, T, n, n)`` dense
  blocks added to ``H[t, t-1]`` (per-segment terms: collision checks between steps);
  returns ``x`` ``(B, T, n)``. Systems of up to
  `UNROLLED_MAX` joints run on unrolled components with the batch as the minor axis (one
  fused loop per scan step; ~3x faster, compiles in seconds more), larger ones on batched
  ``einsum`` products. A pivot that is not positive (a factorisation that fails) is floored
  at a tiny value: the step is finite and useless, and the LM loop rejects it.
- `dense` ``(diagonal, off_diagonal)``: the same matrix as ``(B, T n, T n)`` (tests).
"""

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

UNROLLED_MAX = 8
"""Joints per step up to which the factorisation runs on unrolled components (as
`solvers._lm.UNROLLED_MAX`)."""
PIVOT_FLOOR = 1e-30


def solve(
    diagonal: jax.Array, off_diagonal: jax.Array, rhs: jax.Array, first: jax.Array | None = None
) -> jax.Array:
    """``x`` with ``H x = rhs`` for the block-banded SPD ``H`` (see the module); ``first``
    ``(B, T, n, n)``: dense blocks added to ``H[t, t-1]`` (zero at ``t = 0``)."""
    n = diagonal.shape[-1]
    if n == 0:
        return rhs
    if n <= UNROLLED_MAX:
        x = _solve_components(
            jnp.transpose(diagonal, (1, 2, 3, 0)),
            jnp.transpose(off_diagonal, (1, 2, 3, 0)),
            jnp.transpose(rhs, (1, 2, 0)),
            None if first is None else jnp.transpose(first, (1, 2, 3, 0)),
        )
        return jnp.transpose(x, (2, 0, 1))
    return _solve_blocks(diagonal, off_diagonal, rhs, first)


def dense(diagonal: Any, off_diagonal: Any, first: Any = None) -> np.ndarray:
    """The matrix of `solve`'s arguments, ``(B, T n, T n)``."""
    b, t, n, _ = diagonal.shape
    p = off_diagonal.shape[2]
    h = np.zeros((b, t * n, t * n), diagonal.dtype)
    diagonal, off_diagonal = np.asarray(diagonal), np.asarray(off_diagonal)
    for s in range(t):
        h[:, s * n : (s + 1) * n, s * n : (s + 1) * n] = diagonal[:, s]
        if first is not None and s >= 1:
            block = np.asarray(first)[:, s]
            h[:, s * n : (s + 1) * n, (s - 1) * n : s * n] += block
            h[:, (s - 1) * n : s * n, s * n : (s + 1) * n] += np.swapaxes(block, -1, -2)
        for k in range(1, p + 1):
            if s - k >= 0:
                for j in range(n):
                    value = off_diagonal[:, s, k - 1, j]
                    h[:, s * n + j, (s - k) * n + j] += value
                    h[:, (s - k) * n + j, s * n + j] += value
    return h


def _zero(x: Any) -> bool:
    return isinstance(x, float) and x == 0.0


def _dot(pairs: Any) -> Any:
    """``sum(a * b)`` over ``pairs``, leaving out literal zeros (no XLA op for them)."""
    total: Any = 0.0
    for a, b in pairs:
        if _zero(a) or _zero(b):
            continue
        total = a * b if _zero(total) else total + a * b
    return total


def _solve_components(diagonal: Any, off_diagonal: Any, rhs: Any, first: Any) -> jax.Array:
    """`solve` on ``(T, n, n, B)``, ``(T, p, n, B)``, ``(T, n, B)``: each scan step works on
    ``(B,)`` components (XLA fuses a step into a few vectorised loops)."""
    steps, n, _, batch = diagonal.shape
    p = off_diagonal.shape[1]
    dtype = diagonal.dtype
    # the carry: rows t-1 .. t-p of L, each [L[r, r], L[r, r-1], ..., L[r, r-p]], and y
    eye = jnp.broadcast_to(jnp.eye(n, dtype=dtype)[..., None], (n, n, batch))
    rows0 = jnp.broadcast_to(
        jnp.concatenate([eye[None], jnp.zeros((p, n, n, batch), dtype)])[None],
        (p, p + 1, n, n, batch),
    )
    y0 = jnp.zeros((p, n, batch), dtype)

    def step(carry: Any, xs: Any) -> Any:
        rows, ys = carry
        h_tt, h_low, g_t = xs[:3]
        previous = [
            [[[rows[r, k, i, j] for j in range(n)] for i in range(n)] for k in range(p + 1)]
            for r in range(p)
        ]
        previous_y = [[ys[r, i] for i in range(n)] for r in range(p)]
        new: list[Any] = [None] * (p + 1)  # new[k] = L[t, t-k]
        for k in range(p, 0, -1):
            row = previous[k - 1]  # row t-k
            s = [[h_low[k - 1, i] if i == j else 0.0 for j in range(n)] for i in range(n)]
            if k == 1 and first is not None:
                s = [[s[i][j] + xs[3][i, j] for j in range(n)] for i in range(n)]
            for l in range(k + 1, p + 1):  # - L[t, t-l] L[t-k, t-l]ᵀ
                a, b = new[l], row[l - k]
                s = [
                    [
                        _subtract(s[i][j], _dot((a[i][m], b[j][m]) for m in range(n)))
                        for j in range(n)
                    ]
                    for i in range(n)
                ]
            pivot = row[0]  # X L[t-k, t-k]ᵀ = S, column by column
            x: list[list[Any]] = [[0.0] * n for _ in range(n)]
            for c in range(n):
                for i in range(n):
                    numerator = _subtract(s[i][c], _dot((x[i][m], pivot[c][m]) for m in range(c)))
                    x[i][c] = 0.0 if _zero(numerator) else numerator / pivot[c][c]
            new[k] = x
        m = [[h_tt[i, j] for j in range(n)] for i in range(n)]
        for k in range(1, p + 1):
            a = new[k]
            m = [
                [_subtract(m[i][j], _dot((a[i][r], a[j][r]) for r in range(n))) for j in range(n)]
                for i in range(n)
            ]
        low: list[list[Any]] = [[0.0] * n for _ in range(n)]
        for j in range(n):
            low[j][j] = jnp.sqrt(
                jnp.maximum(
                    _subtract(m[j][j], _dot((low[j][r], low[j][r]) for r in range(j))), PIVOT_FLOOR
                )
            )
            for i in range(j + 1, n):
                low[i][j] = (
                    _subtract(m[i][j], _dot((low[i][r], low[j][r]) for r in range(j))) / low[j][j]
                )
        new[0] = low
        b = [g_t[i] for i in range(n)]
        for k in range(1, p + 1):
            b = [
                _subtract(b[i], _dot((new[k][i][r], previous_y[k - 1][r]) for r in range(n)))
                for i in range(n)
            ]
        y: list[Any] = [None] * n
        for i in range(n):
            y[i] = _subtract(b[i], _dot((low[i][r], y[r]) for r in range(i))) / low[i][i]

        def full(value: Any) -> Any:
            return jnp.zeros((batch,), dtype) if _zero(value) else value

        row_t = jnp.stack(
            [jnp.stack([jnp.stack([full(v) for v in r]) for r in block]) for block in new]
        )
        y_t = jnp.stack(y)
        rows = jnp.concatenate([row_t[None], rows[:-1]])
        ys = jnp.concatenate([y_t[None], ys[:-1]])
        return (rows, ys), (row_t, y_t)

    xs = (diagonal, off_diagonal, rhs) + (() if first is None else (first,))
    _, (rows, ys) = lax.scan(step, (rows0, y0), xs)
    # back: x_t = L[t,t]^-T (y_t - sum_k L[t+k, t]ᵀ x_{t+k})
    below = jnp.stack(
        [
            jnp.concatenate([rows[k:, k], jnp.zeros((k, n, n, batch), dtype)])
            for k in range(1, p + 1)
        ],
        axis=1,
    )  # (T, p, n, n, B): L[t+k, t]
    x0 = jnp.zeros((p, n, batch), dtype)

    def back(following: Any, xs: Any) -> Any:
        low, y_t, c = xs
        b = [
            y_t[i] - sum(c[k, r, i] * following[k, r] for k in range(p) for r in range(n))
            for i in range(n)
        ]
        x: list[Any] = [None] * n
        for i in reversed(range(n)):
            x[i] = (b[i] - sum(low[r, i] * x[r] for r in range(i + 1, n))) / low[i, i]
        x_t = jnp.stack(x)
        return jnp.concatenate([x_t[None], following[:-1]]), x_t

    _, x = lax.scan(back, x0, (rows[:, 0], ys, below), reverse=True)
    return x


def _subtract(a: Any, b: Any) -> Any:
    if _zero(b):
        return a
    if _zero(a):
        return -b
    return a - b


def _solve_blocks(
    diagonal: jax.Array, off_diagonal: jax.Array, rhs: jax.Array, first: jax.Array | None
) -> jax.Array:
    """`solve` on batched blocks (larger ``n``): the factorisation carries each pivot
    block's inverse ``L[t, t]⁻¹`` so that every other operation is an ``einsum``."""
    batch, steps, n, _ = diagonal.shape
    p = off_diagonal.shape[2]
    dtype = diagonal.dtype
    eye = jnp.eye(n, dtype=dtype)
    inverse0 = jnp.broadcast_to(eye, (p, batch, n, n))
    rows0 = jnp.zeros((p, batch, n, p * n), dtype)  # [L[r, r-1], ..., L[r, r-p]]
    y0 = jnp.zeros((batch, p * n), dtype)  # [y_{t-1}, ..., y_{t-p}]

    def step(carry: Any, xs: Any) -> Any:
        inverses, rows, ys = carry
        h_tt, h_low, g_t = xs[:3]
        new: list[Any] = [None] * (p + 1)
        for k in range(p, 0, -1):
            s = h_low[k - 1][:, :, None] * eye
            if k == 1 and first is not None:
                s = s + xs[3]
            if k < p:
                a = jnp.concatenate(new[k + 1 :], axis=-1)
                s = s - jnp.einsum("bim,bjm->bij", a, rows[k - 1][..., : (p - k) * n])
            new[k] = jnp.einsum("bim,bjm->bij", s, inverses[k - 1])
        row = jnp.concatenate(new[1:], axis=-1)
        m = h_tt - jnp.einsum("bim,bjm->bij", row, row)
        inverse = _cholesky_inverse(m)
        y = jnp.einsum("bij,bj->bi", inverse, g_t - jnp.einsum("bim,bm->bi", row, ys))
        inverses = jnp.concatenate([inverse[None], inverses[:-1]])
        rows = jnp.concatenate([row[None], rows[:-1]])
        ys = jnp.concatenate([y, ys[:, : (p - 1) * n]], axis=-1)
        return (inverses, rows, ys), (inverse, row, y)

    xs = (
        jnp.moveaxis(diagonal, 1, 0),
        jnp.transpose(off_diagonal, (1, 2, 0, 3)),
        jnp.moveaxis(rhs, 1, 0),
    ) + (() if first is None else (jnp.moveaxis(first, 1, 0),))
    _, (inverses, rows, ys) = lax.scan(step, (inverse0, rows0, y0), xs)
    below = jnp.concatenate(
        [
            jnp.concatenate(
                [rows[k:, :, :, (k - 1) * n : k * n], jnp.zeros((k, batch, n, n), dtype)]
            )
            for k in range(1, p + 1)
        ],
        axis=-2,
    )  # (T, B, p n, n): L[t+k, t] stacked

    def back(following: Any, xs: Any) -> Any:
        inverse, y_t, c = xs
        x_t = jnp.einsum("bji,bj->bi", inverse, y_t - jnp.einsum("bmi,bm->bi", c, following))
        return jnp.concatenate([x_t, following[:, : (p - 1) * n]], axis=-1), x_t

    _, x = lax.scan(back, jnp.zeros((batch, p * n), dtype), (inverses, ys, below), reverse=True)
    return jnp.moveaxis(x, 0, 1)


def _cholesky_inverse(a: jax.Array) -> jax.Array:
    """``L⁻¹`` for the Cholesky factor ``L`` of SPD blocks ``(B, n, n)``."""
    low = jnp.linalg.cholesky(a)
    low = jnp.where(jnp.isfinite(low), low, 0.0)
    n = a.shape[-1]
    diag = jnp.maximum(jnp.diagonal(low, axis1=-2, axis2=-1), np.sqrt(PIVOT_FLOOR))
    low = low * (1 - jnp.eye(n, dtype=a.dtype)) + diag[..., None] * jnp.eye(n, dtype=a.dtype)
    eye = jnp.broadcast_to(jnp.eye(n, dtype=a.dtype), a.shape)
    return lax.linalg.triangular_solve(low, eye, left_side=True, lower=True)
