"""Validation of label names (points, orientation frames, bodies, coordinate frames).

A label is a non-empty ``str`` without surrounding white space and without any of the
characters ``|,()[]{}`` (they delimit labels in the printed semantics, e.g.
``Pose((a,[a])|C,(b,[b])|D,[b])``), nor control, zero-width or other invisible format
characters (Unicode categories Cc, Cf, Zl, Zp). Labels are normalised to Unicode NFC, so two
labels that print alike compare alike (``"é"`` typed as one code point or as ``e`` plus a
combining accent is the same label). Anything else raises ``ValueError`` naming the role of
the argument and the bad value.
"""

import functools
import unicodedata

__all__ = ["FORBIDDEN_CHARACTERS", "is_valid_label", "validate_label", "validate_labels"]

FORBIDDEN_CHARACTERS = "|,()[]{}"
_FORBIDDEN = frozenset(FORBIDDEN_CHARACTERS)
_RULE = (
    "labels must be non-empty strings without surrounding white space "
    f"or any of {FORBIDDEN_CHARACTERS}"
)
_RULE_INVISIBLE = "labels must not contain control or invisible characters"


_KNOWN_LABELS: set[str] = set()
_KNOWN_LIMIT = 65536
_STR_ONLY = {str}


_INVISIBLE_CATEGORIES = frozenset({"Cc", "Cf", "Zl", "Zp"})


def _invisible(value: str) -> str | None:
    """The first control or invisible format character of ``value``, if any."""
    return next((c for c in value if unicodedata.category(c) in _INVISIBLE_CATEGORIES), None)


@functools.lru_cache(maxsize=4096)
def _normalised(value: str) -> str | None:
    """The NFC form of the plain string ``value`` if it is a valid label, else ``None``."""
    value = unicodedata.normalize("NFC", value)
    ok = value and value == value.strip() and _FORBIDDEN.isdisjoint(value)
    return value if ok and _invisible(value) is None else None


def is_valid_label(value: object) -> bool:
    """Return whether ``value`` is a valid label name."""
    return isinstance(value, str) and _normalised(str.__str__(value)) is not None


def validate_label(value: object, role: str) -> str:
    """Return ``value`` as a plain ``str`` if it is a valid label, else raise ``ValueError``.

    Args:
        value: the candidate label.
        role: the argument it was given for (``"point"``, ``"ref_body"``, ...), named in the
            error message.
    """
    if not isinstance(value, str):
        raise ValueError(f"invalid {role} label {value!r} of type {type(value).__name__}: {_RULE}")
    plain = str.__str__(value)
    label = _normalised(plain)
    if label is not None:
        return label
    bad = _invisible(plain)
    if bad is not None and plain == plain.strip():
        raise ValueError(
            f"invalid {role} label {value!r}: it contains the invisible character "
            f"U+{ord(bad):04X} ({unicodedata.name(bad, 'unnamed')}): {_RULE_INVISIBLE}"
        )
    raise ValueError(f"invalid {role} label {value!r}: {_RULE}")


def validate_labels(values: tuple[object, ...], roles: tuple[str, ...]) -> tuple[str, ...]:
    """Validate several labels at once (``values[i]`` for role ``roles[i]``).

    Labels already seen are accepted with one set look-up, so constructing semantics objects
    from known names stays cheap.
    """
    try:
        if _KNOWN_LABELS.issuperset(values) and set(map(type, values)) == _STR_ONLY:
            return values  # type: ignore[return-value]
    except TypeError:  # an unhashable value: report it below
        pass
    result = tuple(validate_label(v, role) for v, role in zip(values, roles, strict=True))
    if len(_KNOWN_LABELS) < _KNOWN_LIMIT:
        _KNOWN_LABELS.update(result)
    return result
