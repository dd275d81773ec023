"""The Device: one wgpu device with negotiated features/limits and the managers that hang off it.

Features and limits are settled before the device exists; everything later asks ``device.has(...)``
or ``device.limits`` what it got (never the adapter). wgpu-py raises validation errors at the call
that caused them; ``device.guard(label)`` turns them into ``GpuError`` carrying the object's label, and
the device-lost callback is recorded so the next guarded call reports it as ``DeviceLostError``.
"""

from __future__ import annotations

import logging
import weakref

import wgpu

from ..errors import DeviceLostError, GpuError
from .backend import adapter_summary, choose_adapter

# Optional features benzin uses when the adapter has them (and a fallback path when not).
OPTIONAL_FEATURES = (
    "timestamp-query",
    "timestamp-query-inside-encoders",
    "timestamp-query-inside-passes",
    "immediates",
    "float32-filterable",
    "float32-blendable",  # with the previous: an rgba32float HDR target (render/hdr_format.py)
    "shader-f16",
    "indirect-first-instance",
    "multi-draw-indirect-count",
    "texture-adapter-specific-format-features",
    "rg11b10ufloat-renderable",
    "shader-int64",  # with the next: the compute rasterizer's one-pass 64-bit atomic max
    "shader-int64-atomic-min-max",
)

# Limits benzin reads; all requested at the adapter's maximum.
USED_LIMITS = (
    "max-texture-dimension-2d",
    "max-texture-array-layers",
    "max-bind-groups",
    "max-sampled-textures-per-shader-stage",
    "max-storage-buffers-per-shader-stage",
    "max-storage-textures-per-shader-stage",
    "max-storage-buffer-binding-size",
    "max-uniform-buffer-binding-size",
    "max-buffer-size",
    "max-immediate-size",
    "max-compute-workgroup-storage-size",
    "max-compute-invocations-per-workgroup",
    "max-color-attachment-bytes-per-sample",
)


class Device:
    """A wgpu device plus benzin's managers (queues, shaders, pipelines, descriptors, timers).

    ``device.wgpu`` is the raw ``GPUDevice``; wrappers add identity, caching and safety, not a second API.
    """

    def __init__(self, adapter, wgpu_device, features: frozenset):
        self.adapter = adapter
        self.wgpu = wgpu_device
        self.features = features
        self.limits = dict(wgpu_device.limits)
        self.queue = wgpu_device.queue  # the raw GPUQueue (read every frame: wgpu's property is a call)
        self.info = adapter_summary(adapter)
        self.lost_reason = None
        self._managers = {}
        # Frames benzin's renderers submitted on this device: a frame's read-ahead copy stands for its output only
        # until the next one (which may draw into the same texture; render/read_ahead.py).
        self.frame_submissions = 0

    # --- creation ----------------------------------------------------------------------------
    @classmethod
    def create(cls, backend=None, adapter=None, power_preference="high-performance", label="benzin"):
        """Choose an adapter (see ``backend.choose_adapter``) and open a device on it."""
        chosen = choose_adapter(backend=backend, adapter=adapter, power_preference=power_preference)
        features = frozenset(f for f in OPTIONAL_FEATURES if f in chosen.features)
        limits = {k: v for k, v in chosen.limits.items() if k in USED_LIMITS}
        try:
            raw = chosen.request_device_sync(label=label, required_features=sorted(features), required_limits=limits)
        except Exception as exc:
            raise GpuError(f"could not open a device on {chosen.info.get('device')}: {exc}") from exc
        dev = cls(chosen, raw, features)
        dev._watch_lost()
        return dev

    def _watch_lost(self):
        # wgpu-py 0.32 reports device loss only by logging "The WGPU device was lost (reason)" on the
        # "wgpu" logger (its promise API is not implemented); a handler there records it on every live
        # Device, and the next guarded call raises DeviceLostError.
        _LIVE_DEVICES.add(self)
        _install_lost_handler()

    # --- capabilities ------------------------------------------------------------------------
    def has(self, feature: str) -> bool:
        return feature in self.features

    @property
    def backend(self) -> str:
        return self.info["backend"]

    @property
    def name(self) -> str:
        return self.info["name"]

    def describe(self) -> str:
        feats = ", ".join(sorted(self.features)) or "none"
        lim = ", ".join(f"{k}={self.limits.get(k)}" for k in USED_LIMITS if k in self.limits)
        return (f"{self.name} ({self.backend}, {self.info['type']}, driver {self.info['driver']})\n"
                f"  features: {feats}\n  limits: {lim}")

    # --- error handling ----------------------------------------------------------------------
    def guard(self, label: str) -> "_Guard":
        """Turn wgpu validation/OOM errors raised inside the block into GpuError naming ``label``.

        A plain context-manager class, not ``contextlib.contextmanager``: a frame enters ~20 of these,
        and a generator-based one costs five Python calls per use instead of two.
        """
        if self.lost_reason is not None:
            raise DeviceLostError(f"device lost ({self.lost_reason}) before {label!r}")
        return _Guard(self, label)

    # --- managers (created on first use, one per device) -------------------------------------
    def _manager(self, key, factory):
        m = self._managers.get(key)
        if m is None:
            m = self._managers[key] = factory()
        return m

    @property
    def shaders(self):
        m = self._managers.get("shaders")  # the import only runs once: these are read every frame
        if m is None:
            from .shaders import ShaderManager

            m = self._managers["shaders"] = ShaderManager(self)
        return m

    @property
    def pipelines(self):
        m = self._managers.get("pipelines")
        if m is None:
            from .pipelines import PipelineStates

            m = self._managers["pipelines"] = PipelineStates(self)
        return m

    @property
    def samplers(self):
        m = self._managers.get("samplers")
        if m is None:
            from .samplers import SamplerCache

            m = self._managers["samplers"] = SamplerCache(self)
        return m

    @property
    def descriptors(self):
        from .descriptors import DescriptorManager

        return DescriptorManager.for_device(self)

    @property
    def queues(self):
        m = self._managers.get("queues")
        if m is None:
            from .queues import Queues

            m = self._managers["queues"] = Queues(self)
        return m

    @property
    def graphics_queue(self):
        return self.queues.graphics

    @property
    def copy_queue(self):
        return self.queues.copy

    @property
    def compute_queue(self):
        return self.queues.compute

    # --- small conveniences used everywhere --------------------------------------------------
    def submit(self, command_buffers, queue: str = "graphics"):
        """Submit on a logical queue; returns that queue's fence value for this submission."""
        q = getattr(self.queues, queue)
        return q.submit(command_buffers)

    def wait_idle(self):
        """Block until the GPU has finished everything submitted so far."""
        self.queues.wait_idle()


class _Guard:
    __slots__ = ("device", "label")

    def __init__(self, device, label):
        self.device, self.label = device, label

    def __enter__(self):
        return None

    def __exit__(self, kind, exc, tb):
        if kind is None or not issubclass(kind, wgpu.GPUError):
            return False
        if self.device.lost_reason is not None:
            raise DeviceLostError(f"device lost ({self.device.lost_reason}) during {self.label!r}") from exc
        raise GpuError(f"{self.label}: {str(exc).strip()}") from exc


_LIVE_DEVICES: "weakref.WeakSet[Device]" = weakref.WeakSet()
_handler_installed = False


class _DeviceLostHandler(logging.Handler):
    def emit(self, record):
        msg = record.getMessage()
        if "device was lost" in msg:
            for dev in list(_LIVE_DEVICES):
                if dev.lost_reason is None:
                    dev.lost_reason = msg.strip().splitlines()[0]


def _install_lost_handler():
    global _handler_installed
    if not _handler_installed:
        logging.getLogger("wgpu").addHandler(_DeviceLostHandler(level=logging.ERROR))
        _handler_installed = True


_default = None


def default_device() -> Device:
    """A process-wide device, created on first use (tests and the simple API share it)."""
    global _default
    if _default is None or _default.lost_reason is not None:
        _default = Device.create()
    return _default
