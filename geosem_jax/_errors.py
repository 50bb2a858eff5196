"""Semantic errors, warnings, check modes and the single verdict reporter.

Every semantic rule of the library reports its verdict through [`report`][]. A passing
check logs ``"<subject> is OK."`` at DEBUG level on the ``geosem_jax`` logger; a failing one
builds the paper's message::

    <subject> is NOK since:
    * <reason 1>
    * <reason 2>

and raises [`SemanticError`][], emits a [`SemanticWarning`][] or does nothing, according
to the context-local check mode (``"raise"``, ``"warn"`` or ``"off"``). A failing composition
adds a hint line after the paper's message naming the first labels that differ.

The check mode is held in a `contextvars.ContextVar` and mirrored into a JAX
configuration state that is part of the jit cache key: a function traced under one mode is
traced again under another, so the compilation cache never hides a semantic error, whether
the relations are arguments of the jitted function or closed over by it. The JAX state is
thread-local (as JAX's own context managers); [`get_checks`][] re-aligns it with the
context variable when a mode was set in another context of the same thread (an asyncio
task), and relations passed as arguments also carry the mode in their aux data.
"""

import contextlib
import contextvars
import logging
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Literal, TextIO

__all__ = [
    "CHECK_MODES",
    "CheckMode",
    "SemanticError",
    "SemanticWarning",
    "checks",
    "format_message",
    "get_checks",
    "logger",
    "report",
    "set_checks",
]

CheckMode = Literal["raise", "warn", "off"]
CHECK_MODES: tuple[str, ...] = ("raise", "warn", "off")
LEVELS: tuple[str, ...] = ("Semantic", "CoordSemantic")

logger = logging.getLogger("geosem_jax")

_mode: contextvars.ContextVar[str] = contextvars.ContextVar("geosem_jax_checks", default="raise")
_print_streams: contextvars.ContextVar[tuple[TextIO | None, ...]] = contextvars.ContextVar(
    "geosem_jax_print_checks", default=()
)


def _jit_key_state() -> Any:
    """A JAX configuration state included in the jit cache key and the trace context.

    JAX keys its compilation caches on the values of such states (``jax_enable_x64`` is
    one); ours holds the check mode, so switching modes retraces. It is thread-local, like
    JAX's own context managers. ``None`` if this JAX does not offer the mechanism; relations
    then still carry the mode in their pytree aux data (arguments only).
    """
    try:
        from jax._src import config as jax_config

        return jax_config.config_ext.Config(
            "geosem_jax_check_mode", "raise", include_in_jit_key=True, include_in_trace_context=True
        )
    except (ImportError, AttributeError, TypeError):  # pragma: no cover - other JAX versions
        return None


_mode_key = _jit_key_state()

_PACKAGE_PREFIXES = ("geosem_jax.", "solvers.")
_PACKAGE_NAMES = ("geosem_jax", "solvers")


def format_message(subject: str, reasons: Sequence[str], hint: str | None = None) -> str:
    """Build the paper's ``"<subject> is NOK since:"`` message with one bullet per reason,
    then ``"  (hint: ...)"`` on a line of its own when a hint is given."""
    message = f"{subject} is NOK since:\n" + "\n".join("* " + reason for reason in reasons)
    return message + f"\n  (hint: {hint})" if hint else message


class SemanticError(TypeError):
    """A semantically invalid geometric operation (an error in the program, like a shape error).

    Attributes:
        operation: the subject of the verdict, e.g. ``"Composition of Pose(...) and Pose(...)"``.
        reasons: one entry per violated rule, in the order the rules were checked.
        level: ``"Semantic"`` (coordinate-free check) or ``"CoordSemantic"`` (coordinate frame
            check).
    """

    def __init__(
        self,
        operation: str,
        reasons: Sequence[str] = (),
        level: str = "Semantic",
        hint: str | None = None,
    ) -> None:
        self.operation = operation
        self.reasons = tuple(reasons)
        self.level = level
        self.hint = hint
        super().__init__(format_message(operation, self.reasons, hint))

    def __reduce__(self) -> tuple[type, tuple[str, tuple[str, ...], str, str | None]]:
        return (type(self), (self.operation, self.reasons, self.level, self.hint))


class SemanticWarning(UserWarning):
    """The warning emitted instead of [`SemanticError`][] in ``"warn"`` check mode.

    It carries the same ``operation``, ``reasons``, ``level`` and ``hint`` attributes as the
    error.
    """

    def __init__(
        self,
        message: str,
        operation: str = "",
        reasons: Sequence[str] = (),
        level: str = "Semantic",
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.operation = operation
        self.reasons = tuple(reasons)
        self.level = level
        self.hint = hint

    def __reduce__(self) -> tuple[type, tuple[str, str, tuple[str, ...], str, str | None]]:
        return (type(self), (str(self), self.operation, self.reasons, self.level, self.hint))


def _validate_mode(mode: str) -> str:
    """Return ``mode`` if it is a valid check mode, else raise ``ValueError``."""
    if not isinstance(mode, str) or mode not in CHECK_MODES:
        raise ValueError(
            f"invalid check mode {mode!r}: expected one of " + ", ".join(map(repr, CHECK_MODES))
        )
    return mode


def get_checks() -> str:
    """Return the check mode of the current context (``"raise"`` unless changed)."""
    mode = _mode.get()
    if _mode_key is not None and _mode_key.value != mode:
        _mode_key.set_local(mode)  # re-align the jit key after a mode set in another context
    return mode


def set_checks(mode: CheckMode) -> None:
    """Set the check mode of the current context (``"raise"``, ``"warn"`` or ``"off"``)."""
    _mode.set(_validate_mode(mode))
    if _mode_key is not None:
        _mode_key.set_local(mode)


@contextlib.contextmanager
def checks(mode: CheckMode) -> Iterator[None]:
    """Context manager that sets the check mode for the enclosed block, then restores it.

    The mode is context-local (a `contextvars.ContextVar`): other threads and other
    asyncio tasks keep their own setting. It is part of the jit cache key, so a function
    jitted under one mode is traced (and checked) again under another.
    """
    token = _mode.set(_validate_mode(mode))
    previous = None if _mode_key is None else _mode_key.swap_local(mode)
    try:
        yield
    finally:
        if _mode_key is not None:
            _mode_key.set_local(previous)
        _mode.reset(token)


def _stacklevel_outside_package() -> int:
    """Return the ``warnings.warn`` stacklevel of the first frame outside the package.

    Level 1 is the caller of this function ([`report`][]), so the warning points at the
    user's line that called into the library, however deep the library call chain was.
    """
    frame = sys._getframe(1)
    level = 1
    while frame is not None:
        name = frame.f_globals.get("__name__", "")
        if name not in _PACKAGE_NAMES and not name.startswith(_PACKAGE_PREFIXES):
            return level
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level


def report(
    subject: str | Callable[[], str],
    reasons: Sequence[str],
    level: str,
    hint: str | Callable[[], str] | None = None,
) -> None:
    """Report the verdict of one semantic rule.

    Args:
        subject: the operation checked, e.g. ``"Composition of X and Y"`` or ``"X.inverse()"``;
            either the string or a zero-argument callable building it (called only when the
            string is needed).
        reasons: one text per violated rule; empty when the check passes.
        level: ``"Semantic"`` or ``"CoordSemantic"``.
        hint: an optional line for the user (string or callable), added after the reasons.

    A passing check logs ``"<subject> is OK."`` at DEBUG level (with
    ``extra={"geosem_level": level}``) and prints it to the streams of the enclosing
    [`print_checks`][] blocks. A failing one raises [`SemanticError`][] (mode
    ``"raise"``), emits a [`SemanticWarning`][] (mode ``"warn"``) or does nothing (mode
    ``"off"``). Nothing is logged in mode ``"off"``.
    """
    mode = _mode.get()
    if mode == "off":
        return
    if not reasons:
        streams = _print_streams.get()
        if streams or logger.isEnabledFor(logging.DEBUG):
            text = subject() if callable(subject) else subject
            logger.debug("%s is OK.", text, extra={"geosem_level": level})
            for stream in streams:
                print(f"{level} output: {text} is OK.", file=stream or sys.stdout)
        return
    text = subject() if callable(subject) else subject
    reasons = tuple(reasons)
    hint_text = hint() if callable(hint) else hint
    if mode == "raise":
        raise SemanticError(text, reasons, level, hint_text)
    message = format_message(text, reasons, hint_text)
    warnings.warn(
        SemanticWarning(message, text, reasons, level, hint_text),
        stacklevel=_stacklevel_outside_package(),
    )


@contextlib.contextmanager
def print_checks(stream: TextIO | None = None) -> Iterator[None]:
    """Print every passing check as the paper's listings do, while the block runs.

    Lines read ``Semantic output: Composition of … is OK.`` (coordinate-free rules) or
    ``CoordSemantic output: … is OK.`` (coordinate-frame rules); ``stream`` defaults to
    ``sys.stdout`` (looked up when a line is printed). Context-local like [`checks`][]:
    other threads and tasks print nothing, and no logger setting is touched.
    """
    token = _print_streams.set(_print_streams.get() + (stream,))
    try:
        yield
    finally:
        _print_streams.reset(token)
