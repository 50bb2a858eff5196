"""The public free functions: ``compose``, ``inverse``, ``power``, ``expect`` and ``check``.

Each works on every level: coordinate-free semantics, coordinate semantics and full
relations. The rules themselves live once in `geosem_jax._rules`.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import jax

from geosem_jax import _rules
from geosem_jax._errors import SemanticError, checks
from geosem_jax._relations import Relation, compose_relations, power_relations
from geosem_jax._semantics import Semantics

_X = TypeVar("_X", Relation, Semantics)


def compose(x: _X, y: _X) -> _X:
    """Compose two relations in either argument order; the order is read from the semantics.

    ``compose(Pose(a wrt b), Pose(b wrt c)) == compose(Pose(b wrt c), Pose(a wrt b))`` is
    ``Pose(a wrt c)`` with coordinates ``T_c_b @ T_b_a``. Raises [`SemanticError`][]
    when neither order chains, or when both do (ambiguous).
    """
    if isinstance(x, Relation) and isinstance(y, Relation):
        return compose_relations(x, y)
    if isinstance(x, Semantics) and isinstance(y, Semantics):
        return _rules.compose_semantics(x, y)[0]
    raise TypeError(
        "compose takes two relations or two semantics objects of the same level, got "
        f"{type(x).__name__} and {type(y).__name__}"
    )


def inverse(x: _X) -> _X:
    """``x.inverse()``: the inverse relation, with its inferred semantics."""
    if not isinstance(x, (Relation, Semantics)):
        raise TypeError(f"inverse takes a relation or a semantics object, got {type(x).__name__}")
    return x.inverse()


def power(wrench: Any, twist: Any) -> Any:
    """The power ``f · v + tau · omega`` of a wrench on a twist (same point, frame and body).

    On semantics objects only the check runs (and ``None`` is returned).
    """
    if isinstance(wrench, Relation) or isinstance(twist, Relation):
        return power_relations(wrench, twist)
    _rules.power_semantics(wrench, twist)
    return None


def expect(x: _X, semantics: Semantics) -> _X:
    """Check at an interface that ``x`` has the ``semantics`` expected there; return ``x``.

    Raises [`SemanticError`][] naming every label that differs. Accepts a relation
    (compared through its coordinate semantics) or a semantics object.
    """
    actual = x.semantics if isinstance(x, Relation) else x
    if not isinstance(actual, Semantics):
        raise TypeError(f"expect takes a relation or a semantics object, got {type(x).__name__}")
    _rules.expect_semantics(actual, semantics)
    return x


@dataclass(frozen=True)
class Verdict:
    """The outcome of [`check`][]: ``ok``, the ``error`` if any, and the abstract ``output``."""

    ok: bool
    error: SemanticError | None
    output: Any

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        return "OK" if self.ok else f"NOK: {self.error}"


def check(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Verdict:
    """Check a whole program without numbers: run ``fn`` under `jax.eval_shape`.

    ``args`` may be relations holding ``jax.ShapeDtypeStruct`` coordinates (see
    ``SE3.abstract``), concrete relations or semantics objects. The semantic rules run while
    ``fn`` is traced; no arithmetic is executed. The checks run in ``"raise"`` mode whatever
    the ambient mode (a check always checks). Returns a [`Verdict`][]; errors other than
    [`SemanticError`][] propagate.
    """
    try:
        with checks("raise"):
            output = jax.eval_shape(lambda a, k: fn(*a, **k), args, kwargs)
    except SemanticError as error:
        return Verdict(False, error, None)
    return Verdict(True, None, output)
