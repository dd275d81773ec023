"""Scene -> GPU extraction: a World's models, draws, materials and lights as GPU buffers.

``scene_gpu`` (SceneGPU: batches, per-draw records, version checks), ``geometry`` (the vertex/index
pool), ``materials`` (material records and texture tables), ``lights`` (the light buffer).
"""

from .lights import LightBuffer
from .scene_gpu import Batch, SceneGPU

__all__ = ["Batch", "LightBuffer", "SceneGPU"]
