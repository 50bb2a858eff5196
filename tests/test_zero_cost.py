"""The semantics cost nothing at run time: same compiled program, no retracing."""

import re
import warnings

import chex
import jax
import jax.numpy as jnp
import pytest

import geosem_jax as gs

S = gs.PoseCoordinatesSemantics
O1_B = S("o1", "o1", "O1", "b", "b", "B", "b")
O2_E = S("o2", "o2", "O2", "e", "e", "E", "e")
O2_O1 = S("o2", "o2", "O2", "o1", "o1", "O1", "o1")


def _normalised_hlo(lowered: jax.stages.Lowered) -> str:
    """Optimised HLO text without source metadata (file names, stack frames, op names)."""
    text = lowered.compile().as_text()
    text = re.sub(r", metadata=\{[^}]*\}", "", text)
    lines = [line for line in text.splitlines() if not re.match(r"^\s*\d+ ", line)]
    text = "\n".join(lines)
    # Parameter and instruction names derive from pytree paths: rename them in order.
    names: dict[str, str] = {}
    return re.sub(
        r"%?\b[A-Za-z_][\w]*\.\d+\b",
        lambda m: names.setdefault(m.group(0).lstrip("%"), f"v{len(names)}"),
        text,
    )


def _batched_poses(n: int) -> tuple[gs.SE3, gs.SE3, gs.SE3]:
    keys = jax.random.split(jax.random.PRNGKey(0), 3)
    return tuple(gs.SE3.sample_uniform(k, (n,)) for k in keys)  # type: ignore[return-value]


@pytest.mark.parametrize("n", [1, 256])
def test_checked_spray_chain_compiles_to_the_bare_coordinate_program(n: int) -> None:
    a, b, c = _batched_poses(n)

    def program(o1_b, o2_e, o2_o1):  # type: ignore[no-untyped-def]
        return gs.compose(gs.compose(o2_o1, gs.inverse(o2_e)), o1_b)

    checked = jax.jit(program).lower(gs.Pose(O1_B, a), gs.Pose(O2_E, b), gs.Pose(O2_O1, c))

    def program(o1_b, o2_e, o2_o1):  # type: ignore[no-untyped-def]  # noqa: F811 - same name, same HLO module name
        return o1_b @ (o2_o1 @ o2_e.inverse())

    bare = jax.jit(program).lower(a, b, c)
    assert _normalised_hlo(checked) == _normalised_hlo(bare)


def test_checked_compose_of_vectors_compiles_to_the_bare_sum() -> None:
    x = jnp.ones((128, 6))
    y = jnp.full((128, 6), 2.0)
    t1 = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "r"), x)
    t2 = gs.Twist(gs.TwistCoordinatesSemantics("e", "D", "E", "r"), y)

    def program(a, b):  # type: ignore[no-untyped-def]
        return gs.compose(a, b)

    checked = jax.jit(program).lower(t1, t2)

    def program(a, b):  # type: ignore[no-untyped-def]  # noqa: F811
        return a + b

    assert _normalised_hlo(checked) == _normalised_hlo(jax.jit(program).lower(x, y))


def test_traced_once_for_equal_semantics_and_again_when_they_change() -> None:
    a, b, c = _batched_poses(8)

    @jax.jit
    @chex.assert_max_traces(n=2)
    def program(o2_e, o2_o1):  # type: ignore[no-untyped-def]
        return gs.compose(o2_o1, gs.inverse(o2_e))

    for _ in range(3):
        # Fresh but equal semantics objects each call: a cache hit, no retrace.
        program(gs.Pose(S("o2", "o2", "O2", "e", "e", "E", "e"), b), gs.Pose(O2_O1, c))
    # Other labels: a new trace (the second and last allowed).
    other = gs.PoseCoordinatesSemantics("t", "t", "T", "e", "e", "E", "e")
    other_ref = gs.PoseCoordinatesSemantics("t", "t", "T", "w", "w", "W", "w")
    program(gs.Pose(other, b), gs.Pose(other_ref, c))
    # A third distinct set of semantics would exceed the two traces allowed.
    third = gs.PoseCoordinatesSemantics("u", "u", "U", "e", "e", "E", "e")
    with pytest.raises(AssertionError, match="trace"):
        program(
            gs.Pose(third, b),
            gs.Pose(gs.PoseCoordinatesSemantics("u", "u", "U", "v", "v", "V", "v"), c),
        )
    chex.clear_trace_counter()


def test_semantic_error_raised_while_tracing_before_any_compilation() -> None:
    a, b, _ = _batched_poses(4)
    lowered = []

    def program(x, y):  # type: ignore[no-untyped-def]
        lowered.append(True)
        return gs.compose(x, y)

    with pytest.raises(gs.SemanticError, match="is NOK since"):
        jax.jit(program).lower(gs.Pose(O1_B, a), gs.Pose(O2_E, b))
    assert lowered == [True]  # traced once, failed during the trace


def test_a_program_traced_with_checks_off_is_checked_again_with_checks_on() -> None:
    a, b, _ = _batched_poses(4)
    wrong = (gs.Pose(O1_B, a), gs.Pose(O2_E, b))

    @jax.jit
    def program(x, y):  # type: ignore[no-untyped-def]
        return gs.compose(x, y)

    with gs.checks("off"):
        program(*wrong)  # traced and compiled without checks
    with pytest.raises(gs.SemanticError, match="is NOK since"):
        program(*wrong)  # the default mode retraces, so the error is not hidden by the cache


def test_the_jit_cache_does_not_hide_errors_of_closed_over_semantics() -> None:
    a, b, _ = _batched_poses(4)
    traces: list[str] = []

    def program(x, y):  # type: ignore[no-untyped-def]
        traces.append(gs.get_checks())
        # The relations are built inside: their semantics are closed over, not arguments.
        return gs.compose(gs.Pose(O1_B, x), gs.Pose(O2_E, y)).coordinates

    jitted = jax.jit(program)
    with gs.checks("off"):
        jitted(a, b)  # traced and compiled without checks
        jitted(a, b)  # a cache hit
    assert traces == ["off"]
    with pytest.raises(gs.SemanticError, match="is NOK since"):
        jitted(a, b)  # the mode is part of the cache key: traced again, and checked
    with gs.checks("warn"), pytest.warns(gs.SemanticWarning):
        jitted(a, b)
    assert traces == ["off", "raise", "warn"]
    gs.set_checks("off")
    try:
        jitted(a, b)  # set_checks is part of the key too: the "off" trace is reused
    finally:
        gs.set_checks("raise")
    assert traces == ["off", "raise", "warn"]
    with pytest.raises(gs.SemanticError):
        jitted(a, b)


def test_warn_mode_warns_when_a_jitted_function_is_traced_not_on_cache_hits() -> None:
    a, b, _ = _batched_poses(4)
    wrong = (gs.Pose(O1_B, a), gs.Pose(O2_E, b))
    jitted = jax.jit(gs.compose)
    with gs.checks("warn"):
        with pytest.warns(gs.SemanticWarning, match="is NOK since"):
            jitted(*wrong)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # the documented behaviour: no second warning
            jitted(*wrong)
        with pytest.warns(gs.SemanticWarning):
            gs.compose(*wrong)  # eager calls warn every time
        with pytest.warns(gs.SemanticWarning):
            gs.compose(*wrong)
