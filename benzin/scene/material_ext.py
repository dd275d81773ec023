"""The PBR extensions of a material (KHR_materials_*), as plain data: what the importer fills in and the
renderer's material table uploads. Defaults are the specifications' (an absent extension is None).

Each texture is a ``model.TextureRef`` (its ``scale`` carries clearcoatNormalTexture.scale). Which
channel each texture's value is read from follows the specifications (R: clearcoat, transmission,
iridescence; G: clearcoat roughness, thickness, iridescence thickness; A: specular, sheen roughness;
RGB: sheen colour, specular colour; anisotropy: RG the direction in tangent space, B the strength;
diffuse transmission: A the factor, RGB the colour). sRGB: sheen, specular and diffuse transmission colour;
the rest are linear.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Clearcoat:  # KHR_materials_clearcoat
    factor: float = 0.0
    texture: object = None
    roughness: float = 0.0
    roughness_texture: object = None
    normal_texture: object = None  # its scale in TextureRef.scale


@dataclass
class Sheen:  # KHR_materials_sheen
    color: tuple = (0.0, 0.0, 0.0)
    color_texture: object = None
    roughness: float = 0.0
    roughness_texture: object = None


@dataclass
class Specular:  # KHR_materials_specular
    factor: float = 1.0
    texture: object = None
    color: tuple = (1.0, 1.0, 1.0)  # may exceed 1 (the spec allows it; f0 is clamped to 1)
    color_texture: object = None


@dataclass
class Transmission:  # KHR_materials_transmission
    factor: float = 0.0
    texture: object = None


@dataclass
class Volume:  # KHR_materials_volume
    thickness: float = 0.0  # in the mesh's coordinate space; 0: thin-walled
    thickness_texture: object = None
    attenuation_distance: float = np.inf
    attenuation_color: tuple = (1.0, 1.0, 1.0)


@dataclass
class Iridescence:  # KHR_materials_iridescence
    factor: float = 0.0
    texture: object = None
    ior: float = 1.3
    thickness_min: float = 100.0  # nanometres
    thickness_max: float = 400.0
    thickness_texture: object = None


@dataclass
class Anisotropy:  # KHR_materials_anisotropy
    strength: float = 0.0  # [0, 1]: alpha_t = mix(alpha, 1, strength^2) along the direction, alpha_b = alpha
    rotation: float = 0.0  # radians, counter-clockwise from the tangent (+u) towards the bitangent
    texture: object = None  # RG: direction (x 2 - 1) in tangent space, B: strength


@dataclass
class DiffuseTransmission:  # KHR_materials_diffuse_transmission
    factor: float = 0.0  # the share of the diffuse lobe transmitted to the other side (texture A)
    texture: object = None
    color: tuple = (1.0, 1.0, 1.0)  # the transmitted light's colour (texture RGB, sRGB)
    color_texture: object = None


# The extension texture slots in the order of the GPU record (render/extraction/material_ext.py) and
# whether each is sRGB-encoded colour.
EXT_SLOTS = (
    ("clearcoat", "texture", False), ("clearcoat", "roughness_texture", False),
    ("clearcoat", "normal_texture", False), ("sheen", "color_texture", True), ("sheen", "roughness_texture", False),
    ("specular", "texture", False), ("specular", "color_texture", True), ("transmission", "texture", False),
    ("volume", "thickness_texture", False), ("iridescence", "texture", False),
    ("iridescence", "thickness_texture", False), ("anisotropy", "texture", False),
    ("diffuse_transmission", "texture", False), ("diffuse_transmission", "color_texture", True),
)


def ext_texture_refs(mat) -> list:
    """The TextureRef (or None) of each EXT_SLOTS slot of a material."""
    out = []
    for ext, attr, _ in EXT_SLOTS:
        e = getattr(mat, ext, None)
        out.append(None if e is None else getattr(e, attr))
    return out
