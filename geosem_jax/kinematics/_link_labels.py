"""The ``(frame, body)`` label names of the links of a kinematic model."""

from collections.abc import Mapping

from geosem_jax._labels import validate_label

__all__ = ["resolve_labels"]


def resolve_labels(
    links: tuple[str, ...], labels: Mapping[str, tuple[str, str]] | None, what: str = "chain"
) -> dict[str, tuple[str, str]]:
    """``{link: (frame, body)}`` for every link, defaults filled in, checked.

    ``what`` names the model in messages (``"chain"``, ``"tree"``)."""
    resolved = {link: (link, link) for link in links}
    if labels is not None:
        if not isinstance(labels, Mapping):
            raise ValueError(
                f"labels must map link names to (frame, body) label pairs, got "
                f"{type(labels).__name__}"
            )
        for link, pair in labels.items():
            if link not in resolved:
                raise ValueError(
                    f"labels names link {link!r}, which is not a link of the {what}; "
                    f"links: {list(links)}"
                )
            if isinstance(pair, str) or not isinstance(pair, tuple | list) or len(pair) != 2:
                raise ValueError(
                    f"labels[{link!r}] must be a (frame, body) pair of label names, got {pair!r}"
                )
            frame = validate_label(pair[0], f"frame (for link {link!r})")
            body = validate_label(pair[1], f"body (for link {link!r})")
            resolved[link] = (frame, body)
    for link in links:
        if labels is None or link not in labels:
            try:
                validate_label(link, "frame")
            except ValueError as error:
                raise ValueError(
                    f"link name {link!r} is not a valid label ({error}); give it one with "
                    f"labels={{{link!r}: (frame, body)}}"
                ) from None
    seen: dict[str, str] = {}
    for link, (frame, _body) in resolved.items():
        if frame in seen:
            raise ValueError(
                f"links {seen[frame]!r} and {link!r} have the same frame label {frame!r}; "
                f"every link of the {what} needs its own frame label"
            )
        seen[frame] = link
    return resolved
