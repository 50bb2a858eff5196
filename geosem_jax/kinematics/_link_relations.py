"""One relation per link over one array: [`LinkRelations`][] and [`LinkPoses`][].

A tree's forward kinematics is one relation per link (a Pose; link twists, a Twist) that all
share one array: the coordinates of every link stacked on a *link axis*, the last batch axis
(``(*batch, L)``). [`LinkRelations`][] is that array with the links' names and semantics
as static metadata, read as an immutable ``Mapping[str, relation]``:

- ``rel[link]`` is the relation of ``link``: its semantics and a static slice of the array
  (fused into its consumer by XLA inside the user's ``jit``);
- iteration, ``keys()``/``values()``/``items()`` follow the links' order, ``len`` is ``L``;
- ``rel.coordinates`` is the one array (a pytree: an ``SE3`` batched ``(*batch, L)`` for
  poses, an array ``(*batch, L, 6)`` for twists); ``rel.links`` the names, ``rel.semantics``
  the semantics in that order;
- a pytree whose only leaves are those of ``coordinates`` (the names, semantics and check mode
  are its aux data, as for the relations), so it passes through ``jit``, ``vmap``, ``grad``,
  ``lax.map`` and ``shard_map``; picklable.

A subclass names its relation class (``class LinkPoses(LinkRelations, relation=Pose)``);
nothing else is needed. Link twists, say, are ``class LinkTwists(LinkRelations,
relation=Twist)`` over an array ``(*batch, L, 6)``: `LinkRelations._make` builds one from
the stacked coordinates, the links and one ``TwistCoordinatesSemantics`` per link.
"""

from collections.abc import Iterator, Mapping
from typing import Any, ClassVar, Generic, TypeVar

import jax
from jax import lax

from geosem_jax._errors import get_checks
from geosem_jax._relations import Pose, Relation, Twist
from geosem_jax._semantics import CoordinatesSemantics

__all__ = ["LinkPoses", "LinkRelations", "LinkTwists"]

R = TypeVar("R", bound=Relation)


def _at_link(coordinates: Any, index: int) -> Any:
    """The coordinates of the link in row ``index``: every leaf sliced statically on its link
    axis (the axis before the last, which holds one element's parameters)."""
    return jax.tree_util.tree_map(
        lambda leaf: lax.index_in_dim(leaf, index, axis=leaf.ndim - 2, keepdims=False),
        coordinates,
    )


def _rebuild(cls: Any, links: Any, semantics: Any, coordinates: Any) -> Any:
    """Unpickle (see `LinkRelations.__reduce__`)."""
    return cls._make(links, semantics, coordinates)


class LinkRelations(Mapping[str, R], Generic[R]):
    """The relations of every link of a model over one array (see the module).

    ``coordinates`` holds each leaf as ``(*batch, L, k)``: link ``i`` (``links[i]``, with
    ``semantics[i]``) is row ``i`` of the link axis. ``rel[link] == relation(semantics[i],
    coordinates at row i)``.
    """

    __slots__ = ("_links", "_semantics", "_coordinates", "_index")
    relation: ClassVar[type[Relation]]
    """The relation class of each link's value."""

    _links: tuple[str, ...]
    _semantics: tuple[CoordinatesSemantics, ...]
    _coordinates: Any
    _index: dict[str, int]

    def __init_subclass__(cls, relation: type[Relation] | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if relation is None:
            return
        cls.relation = relation
        # The aux data is the names, the semantics *and the check mode*, as for relations.
        jax.tree_util.register_pytree_node(
            cls,
            lambda r: ((r._coordinates,), (r._links, r._semantics, get_checks())),
            lambda aux, children: cls._make(aux[0], aux[1], children[0]),
        )

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            f"{type(self).__name__} is returned by the kinematics "
            f"(tree.forward_kinematics(q), tree.velocities(q, qdot)); it is not constructed "
            f"directly"
        )

    @classmethod
    def _make(
        cls,
        links: tuple[str, ...],
        semantics: tuple[CoordinatesSemantics, ...],
        coordinates: Any,
    ) -> Any:
        """From the link names, their semantics and the stacked coordinates (no checks: the
        kinematics built them consistent)."""
        obj = object.__new__(cls)
        set_ = object.__setattr__
        set_(obj, "_links", tuple(links))
        set_(obj, "_semantics", tuple(semantics))
        set_(obj, "_coordinates", coordinates)
        set_(obj, "_index", {link: i for i, link in enumerate(links)})
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self._links, self._semantics, self._coordinates))

    # -- the mapping --------------------------------------------------------------------------
    def __getitem__(self, link: str) -> R:
        index = self._index.get(link) if isinstance(link, str) else None
        if index is None:
            raise KeyError(
                f"{link!r} is not a link of these {self.relation.kind.lower()}s; links: "
                f"{list(self._links)}"
            )
        coordinates = self._coordinates
        if isinstance(coordinates, tuple):  # CasADi: one element per link
            value = coordinates[index]
        else:
            value = _at_link(coordinates, index)
        return self.relation._make(self._semantics[index], value)  # type: ignore[return-value]

    def __iter__(self) -> Iterator[str]:
        return iter(self._links)

    def __len__(self) -> int:
        return len(self._links)

    def __contains__(self, link: object) -> bool:
        return isinstance(link, str) and link in self._index

    # -- the array ----------------------------------------------------------------------------
    @property
    def coordinates(self) -> Any:
        """All links' coordinates in one pytree, the link axis last among the batch axes.

        For a CasADi joint vector (no arrays, no batch), a tuple of one element per link.
        """
        return self._coordinates

    @property
    def links(self) -> tuple[str, ...]:
        """The link names, in the order of the link axis."""
        return self._links

    @property
    def semantics(self) -> tuple[CoordinatesSemantics, ...]:
        """The semantics of each link's relation, in the order of `links`."""
        return self._semantics

    @property
    def batch_axes(self) -> tuple[int, ...]:
        """The batch shape of each link's relation (the link axis excluded)."""
        if isinstance(self._coordinates, tuple):
            return ()
        leaf = jax.tree_util.tree_leaves(self._coordinates)[0]
        return tuple(leaf.shape[:-2])

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self._links)} links, batch_axes={self.batch_axes})"


class LinkPoses(LinkRelations[Pose], relation=Pose):
    """The pose of every link of a tree or chain: ``Mapping[str, Pose]`` over one ``SE3``.

    ``poses[link]`` is ``Pose((link,[link])|link,(base,[base])|base,[base])`` (with the
    model's labels; w.r.t. the base pose's reference when one was given) whose coordinates are
    row ``links.index(link)`` of `coordinates`, one ``SE3`` batched ``(*batch, L)``:
    ``poses.coordinates[..., i]`` is ``T_base_link`` of ``poses.links[i]``.
    """

    __slots__ = ()


class LinkTwists(LinkRelations[Twist], relation=Twist):
    """The twist of every link of a tree or chain w.r.t. the base: ``Mapping[str, Twist]``
    over one array ``(*batch, L, 6)`` (rows ``(v, ω)``), from ``tree.velocities(q, qdot)``.

    ``twists[link]`` is the link's twist in the representation asked for (by default
    ``Twist(link|link,base,[base])``, pinocchio's ``LOCAL_WORLD_ALIGNED``), whose coordinates
    are row ``links.index(link)`` of `coordinates`. For a CasADi joint vector,
    `coordinates` is a tuple of one ``6x1`` expression per link.
    """

    __slots__ = ()
