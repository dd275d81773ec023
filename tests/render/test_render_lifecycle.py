"""What a Renderer owns: ``close()`` frees every GPU object it made, the environment cache evicts the
least recently used entry, and the caller's camera is never written to."""

import numpy as np
import pytest

from benzin.scene import Environment, PerspectiveCamera, PointLight, Transform, uv_sphere


def sky(seed):
    return np.random.default_rng(seed).random((8, 16, 3)).astype(np.float32) + 0.1


@pytest.mark.gpu
def test_close_frees_every_gpu_object_the_renderer_made(ref, monkeypatch):
    from benzin.gpu.buffer import Buffer
    from benzin.gpu.texture import Texture

    made, destroyed = [], set()
    for cls in (Buffer, Texture):
        init, destroy = cls.__init__, cls.destroy

        def tracked_init(self, *a, _init=init, **kw):
            _init(self, *a, **kw)
            made.append(self)

        def tracked_destroy(self, _destroy=destroy):
            destroyed.add(id(self))
            _destroy(self)

        monkeypatch.setattr(cls, "__init__", tracked_init)
        monkeypatch.setattr(cls, "destroy", tracked_destroy)
    world = ref.world_of((uv_sphere(1.0, 8, 16), ref.material()))
    world.create_entity(Transform(translation=np.array([1.0, 2.0, 2.0])), PointLight((1, 1, 1), 5.0, 6.0))
    world.create_entity(Environment(sky(1)))
    from benzin.gpu.timers import GpuTimers

    r = ref.renderer((32, 24), keep_gbuffer=False)
    timers = r.timers = GpuTimers(r.device)  # raw query sets and buffers (not benzin Buffers)
    cam = ref.camera((0, 0.5, 4.0), (0, 0, 0), aspect=32 / 24)
    for mode in ("compute", "fragment"):  # two plans: the pool's transients of both
        r.settings.lighting = mode
        r.render(world, cam, want_hdr=True)
    r.close()
    assert timers._slots == [] and r.timers is None
    # The descriptor tables and the DFG tables belong to the device (shared by every renderer on it, made by
    # whichever renderer first needs them), not to one renderer.
    device_owned = ("descriptor", "env.dfg.")
    leaked = [obj.label for obj in made if id(obj) not in destroyed and not obj.label.startswith(device_owned)]
    assert leaked == [], "\n".join(leaked)
    assert len(made) > 10  # the scene, lights, environment, uniforms and transients were all seen


@pytest.mark.gpu
def test_environment_cache_evicts_the_least_recently_used(device):
    from benzin.render.environment import EnvironmentCache

    cache = EnvironmentCache(device, capacity=4)
    sources = [sky(i) for i in range(6)]
    maps = [cache.get(s, 8) for s in sources[:4]]
    assert cache.get(sources[0], 8) is maps[0]  # a hit makes the first one the most recently used
    fifth = cache.get(sources[4], 8)
    assert len(cache) == 4 and not maps[1].built and maps[1].params is not None
    assert cache.get(sources[3], 8) is maps[3] and cache.get(sources[0], 8) is maps[0]  # kept
    assert cache.get(sources[4], 8) is fifth
    cache.get(sources[5], 8)  # evicts the oldest use: sources[2]
    assert cache.get(sources[0], 8) is maps[0] and cache.get(sources[3], 8) is maps[3]
    cache.clear()
    assert len(cache) == 0


@pytest.mark.gpu
@pytest.mark.parametrize("mode", ["compute", "fragment"])
def test_the_callers_camera_is_only_read(ref, mode):
    """A perspective camera is drawn at the output's aspect ratio, but its own ``aspect`` stays."""
    world = ref.world_of((uv_sphere(1.0, 8, 16), ref.material()))
    cam = PerspectiveCamera(yfov=np.radians(40.0), aspect=1.0, znear=0.01)
    cam.look_at((0, 0, 4.0), (0, 0, 0))
    before = (cam.aspect, cam.world_from_view.copy())
    r = ref.renderer((48, 24), lighting=mode)
    wide = r.render(world, cam).read()
    assert cam.aspect == before[0] and np.array_equal(cam.world_from_view, before[1])
    cam.aspect = 2.0  # the aspect the renderer draws at anyway: the very same image
    assert np.array_equal(r.render(world, cam).read(), wide)
    r.close()
