"""Scene -> GPU extraction: a World's models, draws, materials and lights as GPU buffers.

``scene_gpu`` (SceneGPU: batches, per-draw records, version checks), ``batch`` (one draw batch),
``batch_summary`` / ``batch_order`` (what passes ask of the batches; blended ones far to near),
``placement_groups`` (an entity's N placements grouped into batches), ``geometry`` (the vertex/index
pool), ``materials`` (material records and texture tables), ``lights`` (the light buffer).
"""

from .lights import LightBuffer
from .batch import Batch
from .scene_gpu import SceneGPU

__all__ = ["Batch", "LightBuffer", "SceneGPU"]
