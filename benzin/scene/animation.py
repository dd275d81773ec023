"""Playing glTF animations on model instances: ``Animator`` for one entity, ``AnimationSystem`` for all.

An animated entity has a ``ModelInstance``, a :class:`~benzin.scene.pose.Pose` and an
:class:`AnimationState` (which clip, time, speed, loop, playing). ``Animator(world, entity)`` adds the
latter two and drives them::

    anim = Animator(world, entity)          # or Animator(world, model_instance_component)
    anim.set_time(1.25)                     # pose at t = 1.25 s of the first animation, now
    anim.play("Walk", speed=1.0, loop=True)
    anim.update(dt)                         # or benzin.scene.animation.update(world, dt) for all

Time rules: ``set_time(t)`` samples exactly at t; before the first key every channel holds its first
value, after the last key its last value. While playing, ``update(dt)`` advances by ``dt * speed``
(negative speeds run backwards); with ``loop`` the time wraps into [0, duration), otherwise it stops
at 0 or at the end and ``playing`` turns False. A zero-duration animation (every channel a single
key, or keys only at t = 0) always shows its first keys. Each evaluation starts from the rest pose,
so switching clips never leaves a previous clip's values behind.

``AnimationSystem.update(world, dt)`` batches: poses of one model share one ``PoseArrays`` block,
and each (model, clip) group is evaluated for all its playing instances in one vectorised call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .components import ModelInstance
from .ecs import Processor, World
from .pose import Pose, rig_for


@dataclass(eq=False)
class AnimationState:
    """Which animation of the entity's model plays, and where it is."""

    animation: int = 0  # index into Model.animations
    time: float = 0.0  # seconds
    speed: float = 1.0
    loop: bool = True
    playing: bool = False


def find_animation(model, which) -> int:
    """Index of animation ``which`` (a name, an index or its string) in ``model``; ConfigError if absent."""
    names = [a.name for a in model.animations]
    if not names:
        raise ConfigError(f"{model.path}: the model has no animations")
    if which is None:
        return 0
    if isinstance(which, (int, np.integer)) and not isinstance(which, bool):
        if 0 <= which < len(names):
            return int(which)
    elif isinstance(which, str):
        if which in names:
            return names.index(which)
        if which.isdigit() and int(which) < len(names):
            return int(which)
    raise ConfigError(f"animation {which!r} not found; {model.path} has: {names}")


def advance(time, dt, speed, duration, loop):
    """Vectorised playback step -> (new time, still playing); see the module doc for the rules."""
    t = np.asarray(time, np.float64) + float(dt) * np.asarray(speed, np.float64)
    d = np.asarray(duration, np.float64)
    loop = np.asarray(loop, bool)
    wrapped = np.where(d > 0, np.mod(t, np.where(d > 0, d, 1.0)), 0.0)
    clamped = np.clip(t, 0.0, d)
    speed = np.asarray(speed, np.float64)
    ended = ~loop & (((speed > 0) & (t >= d)) | ((speed < 0) & (t <= 0.0)))
    return np.where(loop, wrapped, clamped), ~ended


def _entity_of(world: World, target) -> int:
    if isinstance(target, (int, np.integer)) and not isinstance(target, bool):
        if not world.entity_exists(int(target)):
            raise ConfigError(f"Animator: entity {target} does not exist")
        return int(target)
    if isinstance(target, ModelInstance):
        for e, inst in world.get_component(ModelInstance):
            if inst is target:
                return e
        raise ConfigError("Animator: that ModelInstance is not in the world")
    raise ConfigError(f"Animator: expected an entity or a ModelInstance, got {type(target).__name__}")


def ensure_pose(world: World, entity: int) -> Pose:
    """The entity's Pose, (re)made when missing or made for another model."""
    inst = world.try_component(entity, ModelInstance)
    if inst is None:
        raise ConfigError(f"Animator: entity {entity} has no ModelInstance")
    pose = world.try_component(entity, Pose)
    if pose is None or pose.model is not inst.model:
        pose = Pose(inst.model)
        world.add_component(entity, pose)
    return pose


def evaluate(pose: Pose, animation: int, time: float) -> None:
    """Pose one instance at ``time`` of ``animation`` (rest pose first), matrices recomputed."""
    rows = slice(pose.row, pose.row + 1)
    pose.arrays.reset(rows)
    if pose.model.animations:
        pose.arrays.apply(pose.rig.clip(animation), rows, np.array([time], np.float64))
    pose.arrays.update(rows)


class Animator:
    """Plays the animations of one entity's model; see the module doc."""

    def __init__(self, world: World, target, animation=None):
        self.world = world
        self.entity = _entity_of(world, target)
        pose = ensure_pose(world, self.entity)
        self.model = pose.model
        self.state = world.try_component(self.entity, AnimationState)
        if self.state is None:
            self.state = AnimationState()
            world.add_component(self.entity, self.state)
        if animation is not None:
            self.state.animation = find_animation(self.model, animation)

    @property
    def pose(self) -> Pose:
        return ensure_pose(self.world, self.entity)

    @property
    def animations(self) -> list:
        """[(name, duration in seconds)] of the model's animations."""
        return [(a.name, a.duration) for a in self.model.animations]

    @property
    def duration(self) -> float:
        return self.model.animations[self.state.animation].duration if self.model.animations else 0.0

    @property
    def time(self) -> float:
        return self.state.time

    @property
    def playing(self) -> bool:
        return self.state.playing

    def play(self, name=None, speed: float = 1.0, loop: bool = True) -> "Animator":
        """Start (or resume) ``name`` (default: the current one); another clip restarts at t = 0."""
        index = find_animation(self.model, name if name is not None else self.state.animation)
        if not np.isfinite(speed):
            raise ConfigError(f"Animator.play: speed must be finite, got {speed}")
        if index != self.state.animation:
            self.state.time = 0.0 if speed >= 0 else self.model.animations[index].duration
        self.state.animation, self.state.speed, self.state.loop = index, float(speed), bool(loop)
        self.state.playing = True
        evaluate(self.pose, index, self.state.time)
        return self

    def pause(self) -> None:
        self.state.playing = False

    def set_time(self, t: float) -> "Animator":
        """Pose the entity at exactly ``t`` seconds of the current animation (clamped to its keys)."""
        find_animation(self.model, self.state.animation)  # ConfigError for a model without animations
        t = float(t)
        if not np.isfinite(t):
            raise ConfigError(f"Animator.set_time: time must be finite, got {t}")
        self.state.time = t
        evaluate(self.pose, self.state.animation, t)
        return self

    def update(self, dt: float) -> None:
        """Advance by ``dt`` seconds if playing, and pose the entity."""
        st = self.state
        if not st.playing:
            return
        t, playing = advance(st.time, dt, st.speed, self.duration, st.loop)
        st.time, st.playing = float(t), bool(playing)
        evaluate(self.pose, st.animation, st.time)


class AnimationSystem(Processor):
    """Advances and evaluates every playing AnimationState of a world, batched per model and clip."""

    def __init__(self):
        self._key = None
        self._groups: list = []  # (PoseArrays, [AnimationState] in row order)
        self.last_evaluated = 0

    def process(self, dt: float) -> None:
        self.update(self.world, dt)

    def _regroup(self, world: World) -> None:
        by_rig: dict = {}
        for e, (inst, pose, state) in world.get_components(ModelInstance, Pose, AnimationState):
            if pose.model is inst.model:
                by_rig.setdefault(id(pose.rig), (pose.rig, []))[1].append((pose, state))
        self._groups = []
        for rig, members in by_rig.values():
            arrays = members[0][0].arrays
            same = arrays.count == len(members) and all(
                p.arrays is arrays and p.row == i for i, (p, _) in enumerate(members))
            if not same:
                arrays = rig.new_arrays(len(members))
                for row, (pose, _) in enumerate(members):
                    pose.adopt(arrays, row)
            self._groups.append((arrays, [s for _, s in members]))
        self._key = (world.uid, world.version)

    def update(self, world: World, dt: float) -> int:
        """Advance playing animations by ``dt`` and pose them; returns how many instances were posed."""
        if self._key != (world.uid, world.version):
            self._regroup(world)
        total = 0
        for arrays, states in self._groups:
            n = len(states)
            playing = np.fromiter((s.playing for s in states), bool, n)
            if not playing.any():
                continue
            rig = arrays.rig
            if not rig.durations.size:
                continue  # a model without animations has nothing to play
            clip = np.fromiter((s.animation for s in states), np.int64, n)
            durations = rig.durations[clip]
            t, still = advance(np.fromiter((s.time for s in states), np.float64, n), dt,
                               np.fromiter((s.speed for s in states), np.float64, n), durations,
                               np.fromiter((s.loop for s in states), bool, n))
            rows_all = np.flatnonzero(playing)
            for i in rows_all:
                states[i].time, states[i].playing = float(t[i]), bool(still[i])
            whole = rows_all.size == n
            for c in np.unique(clip[rows_all]):
                rows = rows_all[clip[rows_all] == c]
                sel = slice(None) if whole and rows.size == n else rows
                arrays.reset(sel)
                arrays.apply(rig.clip(int(c)), sel, t[rows])
            arrays.update(slice(None) if whole else rows_all)
            total += int(rows_all.size)
        self.last_evaluated = total
        return total


def update(world: World, dt: float, system: AnimationSystem | None = None) -> AnimationSystem:
    """Advance every playing animation of ``world`` by ``dt`` (registering an AnimationSystem if needed)."""
    if system is None:
        system = world.get_processor(AnimationSystem)
    if system is None:
        system = AnimationSystem()
        world.add_processor(system, priority=1100)  # before the transform system (1000)
    system.update(world, dt)
    return system


__all__ = ["AnimationState", "AnimationSystem", "Animator", "advance", "evaluate", "find_animation", "rig_for",
           "update"]
