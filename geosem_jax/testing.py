"""Helpers for users' own trace-time semantic tests (paper §5.5): no numbers are computed.

::

    from geosem_jax import testing

    def test_my_controller_returns_a_tool_twist():
        testing.assert_semantics(
            my_controller, pose_abstract, expected=gs.TwistCoordinatesSemantics("t", "T", "B", "b")
        )

    def test_my_filter_rejects_a_pose_in_the_wrong_frame():
        testing.assert_semantic_error(my_filter, wrong_pose, match="Coordinate frame of")

Arguments may be relations with abstract coordinates (``gs.SE3.abstract(batch_axes)``,
``jax.ShapeDtypeStruct((3,), dtype)``), concrete relations, or semantics objects.
"""

import re
from collections.abc import Callable
from typing import Any

import jax

from geosem_jax._errors import SemanticError
from geosem_jax._operations import check
from geosem_jax._relations import Relation
from geosem_jax._semantics import Semantics


def _is_semantic_node(x: Any) -> bool:
    return isinstance(x, (Relation, Semantics))


def semantics_of(tree: Any) -> Any:
    """The same tree with each relation replaced by its semantics (semantics kept as they are)."""
    return jax.tree_util.tree_map(
        lambda x: x.semantics if isinstance(x, Relation) else x,
        tree,
        is_leaf=_is_semantic_node,
    )


def assert_semantics(fn: Callable[..., Any], *args: Any, expected: Any, **kwargs: Any) -> Any:
    """Assert that ``fn(*args, **kwargs)`` passes every semantic check and returns ``expected``.

    ``expected`` is a semantics object (or a tree of them matching the output's relations).
    The function is only traced (``jax.eval_shape``). Returns the abstract output.
    """
    verdict = check(fn, *args, **kwargs)
    if not verdict.ok:
        raise AssertionError(f"expected no semantic error, got:\n{verdict.error}")
    actual = semantics_of(verdict.output)
    if actual != expected:
        raise AssertionError(f"semantics differ:\n  actual:   {actual}\n  expected: {expected}")
    return verdict.output


def assert_semantic_error(
    fn: Callable[..., Any], *args: Any, match: str | None = None, **kwargs: Any
) -> SemanticError:
    """Assert that tracing ``fn(*args, **kwargs)`` raises a [`SemanticError`][].

    ``match`` is a regular expression searched in the error message (``re.search``).
    Returns the error for further assertions (``error.reasons``, ``error.level``).
    """
    verdict = check(fn, *args, **kwargs)
    if verdict.ok or verdict.error is None:
        raise AssertionError(
            f"expected a SemanticError, but the checks passed with {semantics_of(verdict.output)}"
        )
    if match is not None and not re.search(match, str(verdict.error)):
        raise AssertionError(f"SemanticError does not match {match!r}:\n{verdict.error}")
    return verdict.error
