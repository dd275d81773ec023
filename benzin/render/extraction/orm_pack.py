"""Occlusion read from the metal-rough texture's red channel: one texture sample for both maps.

glTF's metal-rough texture keeps roughness in G and metalness in B; its R is unused (glTF 2.0, 3.9.2), and
"ORM" files put the occlusion there and point both slots at one image. ``occlusion_in_mr(mat, images)``: the
two slots can share one sample (same uv set, sampler and transform) because they use one image, or two
images of one shape, which ``packed_pixels`` merges at upload (the metal-rough pixels with the occlusion's R).
The merged texture holds exactly both images' texels in the channels the shader reads, and the resize and
the mip filter work per channel, so the sampled values are the ones the two textures gave (no image change).
Batches of such materials get ``FEATURE_OCCLUSION_IN_MR`` (geometry_material.wgsl then skips the occlusion
sample); without it the shader samples the occlusion slot, whose texture id is the merged one: same values.
On llvmpipe each material sample costs ~5 ms per frame of the orbit job at 256² (docs/benchmarks.md).
"""

from __future__ import annotations

import numpy as np

FEATURE_OCCLUSION_IN_MR = "OCCLUSION_IN_MR"


def _image(images, ref):
    if ref is None or not (0 <= ref.image < len(images)) or images[ref.image] is None:
        return None
    return images[ref.image]


def occlusion_in_mr(mat, images) -> bool:
    """Whether ``mat``'s occlusion can be read from its metal-rough texture's red channel."""
    mr, ao = mat.metallic_roughness_texture, mat.occlusion_texture
    a, b = _image(images, mr), _image(images, ao)
    if a is None or b is None or (mr.texcoord, mr.sampler) != (ao.texcoord, ao.sampler):
        return False
    if (mr.transform is None) != (ao.transform is None) or (
            mr.transform is not None and not np.array_equal(mr.transform, ao.transform)):
        return False
    return mr.image == ao.image or a.pixels.shape == b.pixels.shape


def packed_key(mat, images):
    """The upload key of ``mat``'s merged texture, or None (one image already, or not shareable)."""
    if not occlusion_in_mr(mat, images):
        return None
    mr, ao = images[mat.metallic_roughness_texture.image], images[mat.occlusion_texture.image]
    if mr.pixels is ao.pixels:  # one image (or two listing one source, decoded once): one texture already
        return None
    return ("orm", id(mr.pixels), id(ao.pixels))


def packed_pixels(mr: np.ndarray, ao: np.ndarray) -> np.ndarray:
    """The metal-rough pixels with the occlusion's red channel in R."""
    out = np.array(mr, np.uint8, copy=True)
    out[..., 0] = ao[..., 0]
    return out
