"""A small entity-component-system ``World``, modelled on esper's API (own implementation).

Entities are ints; components are arbitrary Python objects keyed by their exact type; processors
are objects with ``process(dt)`` run by :meth:`World.process` in descending priority order.

Design choices (why):
- Queries (:meth:`get_component`, :meth:`get_components`) are cached as lists, and every
  structural change (create/delete entity, add/remove component) drops the cache. Iterating a
  cached list means adding or removing components inside a loop never raises "dict changed size".
- :meth:`delete_entity` is deferred by default so that a processor may delete the entity it is
  looking at; dead entities are purged at the start of :meth:`process` or by
  :meth:`clear_dead_entities`.
- A World's ``uid`` is unique for the process's lifetime (a copy or an unpickled World gets its
  own): caches key on ``(world.uid, world.version)``, never on ``id(world)``, which Python reuses
  for a new World once the old one is freed (stale draws of a dead world).
- Asking for an entity that does not exist is a programming error, not bad user input, so it
  raises :class:`UnknownEntityError` (a ``KeyError``), and a missing component raises
  :class:`MissingComponentError` (also a ``KeyError``), mirroring esper.
"""

from __future__ import annotations

import itertools
import weakref
from typing import Any, Iterator

_world_uids = itertools.count(1)


class UnknownEntityError(KeyError):
    """The entity id was never created or has been deleted."""


class MissingComponentError(KeyError):
    """The entity exists but has no component of the requested type."""


class Processor:
    """Base class of systems; :attr:`world` is set by :meth:`World.add_processor`.

    The processor refers to its world weakly: the world owns its processors, and a strong link
    back made every World a reference cycle, freed only by the cyclic GC's rare full collections
    (a new model in a new World per frame kept every model's arrays alive: +80 MB a frame).
    """

    priority: int = 0
    _world_ref = None

    @property
    def world(self) -> "World | None":
        return self._world_ref() if self._world_ref is not None else None

    @world.setter
    def world(self, world: "World | None") -> None:
        self._world_ref = weakref.ref(world) if world is not None else None

    def __getstate__(self):  # a weak reference does not pickle; the World re-attaches its processors
        state = dict(self.__dict__)
        state.pop("_world_ref", None)
        return state

    def process(self, dt: float) -> None:  # pragma: no cover - interface
        raise NotImplementedError


class World:
    def __init__(self):
        self._next_entity = 1  # 0 is left free so "no entity" can be spelled 0 or None by callers
        self._entities: dict[int, dict[type, Any]] = {}
        self._by_type: dict[type, set[int]] = {}
        self._dead: set[int] = set()
        self._processors: list[Processor] = []
        self._cache: dict[tuple, list] = {}
        self.version = 0  # bumps on every structural change (systems use it to notice new entities)
        self.uid = next(_world_uids)  # never reused, unlike id(self): what per-World caches key on

    def __setstate__(self, state):
        # pickle / copy.deepcopy: the same contents, but another World for every cache; the processors
        # point at this copy again.
        self.__dict__.update(state)
        self.uid = next(_world_uids)
        for p in self._processors:
            p.world = self

    # -- entities ------------------------------------------------------------------------------
    def create_entity(self, *components) -> int:
        e = self._next_entity
        self._next_entity += 1
        self._entities[e] = {}
        for c in components:
            self._attach(e, c)
        self._changed()
        return e

    def delete_entity(self, entity: int, immediate: bool = False) -> None:
        """Delete ``entity``; deferred (safe while iterating) unless ``immediate``."""
        self._check(entity)
        if immediate:
            self._remove_entity(entity)
        else:
            self._dead.add(entity)

    def clear_dead_entities(self) -> None:
        for e in list(self._dead):
            if e in self._entities:
                self._remove_entity(e)
        self._dead.clear()

    def entity_exists(self, entity: int) -> bool:
        return entity in self._entities and entity not in self._dead

    def entities(self) -> list:
        return [e for e in self._entities if e not in self._dead]

    def components_for_entity(self, entity: int) -> tuple:
        self._check(entity)
        return tuple(self._entities[entity].values())

    # -- components ----------------------------------------------------------------------------
    def add_component(self, entity: int, component: Any) -> None:
        """Attach ``component``; an existing component of the same type is replaced."""
        self._check(entity)
        self._attach(entity, component)
        self._changed()

    def remove_component(self, entity: int, component_type: type) -> Any:
        self._check(entity)
        comps = self._entities[entity]
        if component_type not in comps:
            raise MissingComponentError(f"entity {entity} has no {component_type.__name__}")
        comp = comps.pop(component_type)
        self._by_type[component_type].discard(entity)
        if not self._by_type[component_type]:
            del self._by_type[component_type]
        self._changed()
        return comp

    def component_for_entity(self, entity: int, component_type: type) -> Any:
        self._check(entity)
        try:
            return self._entities[entity][component_type]
        except KeyError:
            raise MissingComponentError(f"entity {entity} has no {component_type.__name__}") from None

    def try_component(self, entity: int, component_type: type) -> Any | None:
        """The component, or None if the entity lacks it (or does not exist)."""
        comps = self._entities.get(entity)
        if comps is None or entity in self._dead:
            return None
        return comps.get(component_type)

    def has_component(self, entity: int, component_type: type) -> bool:
        self._check(entity)
        return component_type in self._entities[entity]

    def has_components(self, entity: int, *component_types: type) -> bool:
        self._check(entity)
        comps = self._entities[entity]
        return all(t in comps for t in component_types)

    # -- queries -------------------------------------------------------------------------------
    def get_component(self, component_type: type) -> Iterator:
        """Yield (entity, component) for every live entity with a ``component_type``."""
        key = (component_type,)
        rows = self._cache.get(key)
        if rows is None:
            ents = sorted(self._by_type.get(component_type, ()))
            rows = [(e, self._entities[e][component_type]) for e in ents]
            self._cache[key] = rows
        for e, c in rows:
            if e not in self._dead:
                yield e, c

    def get_components(self, *component_types: type) -> Iterator:
        """Yield (entity, (c1, c2, ...)) for entities having all of ``component_types``."""
        key = tuple(component_types)
        rows = self._cache.get(key)
        if rows is None:
            sets = [self._by_type.get(t, set()) for t in component_types]
            ents = sorted(set.intersection(*sets)) if sets else []
            rows = [(e, tuple(self._entities[e][t] for t in component_types)) for e in ents]
            self._cache[key] = rows
        for e, cs in rows:
            if e not in self._dead:
                yield e, cs

    # -- processors ----------------------------------------------------------------------------
    def add_processor(self, processor: Processor, priority: int = 0) -> None:
        """Register ``processor``; higher priority runs first, ties keep insertion order."""
        processor.priority = priority
        processor.world = self
        self._processors.append(processor)
        # sort is stable, so equal priorities keep the order they were added in
        self._processors.sort(key=lambda p: -p.priority)

    def remove_processor(self, processor_type: type) -> None:
        self._processors = [p for p in self._processors if type(p) is not processor_type]

    def get_processor(self, processor_type: type) -> Processor | None:
        for p in self._processors:
            if type(p) is processor_type:
                return p
        return None

    def process(self, dt: float = 0.0) -> None:
        self.clear_dead_entities()
        for p in list(self._processors):
            p.process(dt)

    # -- internals -----------------------------------------------------------------------------
    def _check(self, entity):
        if entity not in self._entities:
            raise UnknownEntityError(f"entity {entity!r} does not exist")

    def _attach(self, entity, component):
        t = type(component)
        self._entities[entity][t] = component
        self._by_type.setdefault(t, set()).add(entity)

    def _remove_entity(self, entity):
        for t in self._entities.pop(entity):
            s = self._by_type.get(t)
            if s is not None:
                s.discard(entity)
                if not s:
                    del self._by_type[t]
        self._dead.discard(entity)
        self._changed()

    def _changed(self):
        self._cache.clear()
        self.version += 1
