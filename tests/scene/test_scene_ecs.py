import pytest

from benzin.scene.ecs import MissingComponentError, Processor, UnknownEntityError, World


class Pos:
    def __init__(self, x=0):
        self.x = x


class Vel:
    def __init__(self, v=1):
        self.v = v


def test_create_query_and_components():
    w = World()
    a = w.create_entity(Pos(1), Vel(2))
    b = w.create_entity(Pos(3))
    assert [e for e, _ in w.get_component(Pos)] == [a, b]
    assert [(e, c[1].v) for e, c in w.get_components(Pos, Vel)] == [(a, 2)]
    assert w.has_component(b, Pos) and not w.has_component(b, Vel)
    assert w.has_components(a, Pos, Vel) and not w.has_components(b, Pos, Vel)
    assert w.component_for_entity(a, Vel).v == 2
    assert w.try_component(b, Vel) is None
    with pytest.raises(MissingComponentError):
        w.component_for_entity(b, Vel)
    with pytest.raises(UnknownEntityError):
        w.component_for_entity(999, Pos)
    assert issubclass(UnknownEntityError, KeyError)


def test_query_cache_invalidated_on_every_change():
    w = World()
    a = w.create_entity(Pos())
    assert len(list(w.get_components(Pos, Vel))) == 0
    w.add_component(a, Vel())
    assert len(list(w.get_components(Pos, Vel))) == 1
    w.remove_component(a, Vel)
    assert len(list(w.get_components(Pos, Vel))) == 0
    b = w.create_entity(Pos(), Vel())
    assert [e for e, _ in w.get_components(Pos, Vel)] == [b]
    w.delete_entity(b, immediate=True)
    assert list(w.get_components(Pos, Vel)) == []
    assert not w.entity_exists(b)


def test_deferred_deletion_while_iterating():
    w = World()
    ents = [w.create_entity(Pos(i)) for i in range(5)]
    seen = []
    for e, p in w.get_component(Pos):
        seen.append(e)
        w.delete_entity(e)  # must not break the loop
        w.add_component(w.create_entity(), Vel())  # structural change mid-iteration is also safe
    assert seen == ents
    assert not any(w.entity_exists(e) for e in ents)  # hidden immediately...
    assert list(w.get_component(Pos)) == []
    w.process(0.0)  # ...purged at the start of process
    assert all(e not in w._entities for e in ents)
    e = w.create_entity(Pos())
    w.delete_entity(e)
    w.clear_dead_entities()
    assert e not in w._entities


def test_processor_priority_order_and_lookup():
    order = []

    class A(Processor):
        def process(self, dt):
            order.append(("A", dt))

    class B(Processor):
        def process(self, dt):
            order.append(("B", dt))

    class C(Processor):
        def process(self, dt):
            order.append(("C", dt))

    w = World()
    w.add_processor(A(), priority=0)
    w.add_processor(B(), priority=10)
    w.add_processor(C(), priority=5)
    w.process(0.5)
    assert order == [("B", 0.5), ("C", 0.5), ("A", 0.5)]
    assert isinstance(w.get_processor(C), C) and w.get_processor(C).world is w
    w.remove_processor(B)
    order.clear()
    w.process(1.0)
    assert [n for n, _ in order] == ["C", "A"]
    assert w.get_processor(B) is None


def test_processor_deleting_entities_during_process():
    class Killer(Processor):
        def process(self, dt):
            for e, p in self.world.get_component(Pos):
                if p.x < 0:
                    self.world.delete_entity(e)

    w = World()
    w.add_processor(Killer())
    keep = w.create_entity(Pos(1))
    kill = w.create_entity(Pos(-1))
    w.process(0.1)
    assert w.entity_exists(keep) and not w.entity_exists(kill)
