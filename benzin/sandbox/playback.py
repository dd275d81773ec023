"""The sandbox's animation controls (no window, no GPU): which clip plays, play / pause, the time, the speed.

``Playback(world)`` finds the entities whose model has glTF animations and drives all of them together
(the same clip index, time and speed; the sandbox shows one file at a time). ``step(dt)`` advances the
playing clip through the batched ``AnimationSystem`` (one vectorised evaluation per model and clip);
``scrub(t)`` poses every entity at exactly ``t`` (paused or not); the renderer re-deforms the meshes
of the poses that moved. ``K`` toggles play / pause; the UI's Animation panel has the rest.
"""

from __future__ import annotations

import math

from benzin.scene import ModelInstance
from benzin.scene import animation as anim


class Playback:
    def __init__(self, world, autoplay: bool = True):
        self.world = world
        # a scene posed by --animation/--time starts paused at that pose; otherwise clip 0 plays from 0
        posed = next((s for _, s in world.get_component(anim.AnimationState)), None)
        self.animators = [anim.Animator(world, e) for e, inst in list(world.get_component(ModelInstance))
                          if inst.model.animations]
        self.clip = 0
        self.speed = 1.0
        self.loop = True
        self.playing = False
        self._system = None
        if self.animators and posed is not None:
            self.clip, t = posed.animation, posed.time
            for a in self.animators:
                a.state.animation = min(self.clip, len(a.animations) - 1)
                a.set_time(t)
        elif self.animators:
            self.select(0)
            self.set_playing(autoplay)

    @property
    def available(self) -> bool:
        return bool(self.animators)

    @property
    def clips(self) -> list:
        """[(name, duration s)] of the (first) animated model's animations."""
        return self.animators[0].animations if self.animators else []

    @property
    def duration(self) -> float:
        return self.animators[0].duration if self.animators else 0.0

    @property
    def time(self) -> float:
        return self.animators[0].time if self.animators else 0.0

    def select(self, index: int) -> None:
        """Switch every animated entity to clip ``index`` (clamped to the list), from t = 0."""
        if not self.animators:
            return
        self.clip = max(0, min(int(index), len(self.clips) - 1))
        for a in self.animators:
            a.play(min(self.clip, len(a.animations) - 1), speed=self.speed, loop=self.loop)
            a.set_time(0.0)
            if not self.playing:
                a.pause()

    def set_playing(self, on: bool) -> None:
        self.playing = bool(on) and self.available
        for a in self.animators:
            if self.playing:
                a.play(speed=self.speed, loop=self.loop)
            else:
                a.pause()

    def toggle(self) -> None:
        self.set_playing(not self.playing)

    def set_speed(self, speed: float) -> None:
        if math.isfinite(speed):
            self.speed = float(speed)
            for a in self.animators:
                a.state.speed = self.speed

    def scrub(self, t: float) -> None:
        """Pose every entity at ``t`` seconds of the current clip (clamped to [0, duration])."""
        t = min(max(float(t), 0.0), self.duration)
        for a in self.animators:
            a.set_time(t)

    def step(self, dt: float) -> None:
        """Advance the playing clip by ``dt`` seconds (x speed); a non-looping clip stops at its end."""
        if not self.playing or dt <= 0:
            return
        self._system = anim.update(self.world, dt, self._system)
        if not any(a.playing for a in self.animators):
            self.playing = False
