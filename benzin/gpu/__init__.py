"""benzin.gpu: the GPU layer (device, resources, shaders, pipelines, queues, swap chains, tables).

Names are exported lazily (PEP 562): ``import benzin.gpu`` stays cheap and does not import wgpu's
native library until something is actually used. This package never imports benzin.scene or
benzin.render (tests/test_layering.py checks it).
"""

from __future__ import annotations

from ..lazy_exports import lazy_exports

# public name -> submodule that defines it
_EXPORTS = {
    # device & adapters
    "Device": "device", "default_device": "device", "OPTIONAL_FEATURES": "device", "USED_LIMITS": "device",
    "adapter_summary": "backend", "enumerate_adapters": "backend", "choose_adapter": "backend",
    # resources
    "Buffer": "buffer", "grow_buffer": "buffer",
    "Texture": "texture",
    "WgslStruct": "layout",
    "format_info": "formats", "bytes_per_texel": "formats", "mip_count": "formats", "mip_size": "formats",
    "SamplerCache": "samplers",
    # shaders & pipelines
    "ShaderManager": "shaders", "preprocess": "preprocess",
    "PipelineStates": "pipelines", "RenderPipelineConfig": "pipelines", "ComputePipelineConfig": "pipelines",
    "Binding": "pipelines", "ColorTarget": "pipelines",
    # submission & frames
    "Queues": "queues", "Queue": "queues", "Fence": "queues", "FramesInFlight": "queues",
    "CommandList": "commands", "RootConstants": "commands",
    "GpuTimers": "timers",
    "SwapChain": "swapchain", "OffscreenSwapChain": "swapchain", "CanvasSwapChain": "swapchain",
    # bindless emulation
    "DescriptorManager": "descriptors", "TextureHandle": "descriptors",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)
