"""Engine-side model structures: what an importer produces and the renderer uploads.

This is the contract between ``benzin.scene`` (glTF / trimesh importers, procedural meshes) and
``benzin.render`` (geometry pool, material table, texture pools). Everything here is plain numpy
and dataclasses: no GPU objects, so a model can be loaded, inspected and tested without a device.

Conventions (glTF 2.0):
- right-handed, +Y up, metres; counter-clockwise front faces;
- all vertex attributes are float32 arrays, already de-quantized / de-normalized by the importer;
- every primitive is indexed (non-indexed get 0..N-1) and has a ``mode``: ``"triangles"`` (an index
  list, 3 per triangle; glTF strips/fans are converted), ``"lines"`` (2 per segment; glTF
  LINE_STRIP/LINE_LOOP are converted) or ``"points"`` (1 per point). Points and lines keep their
  positions, colours and optional normals in the same fields as triangles; ``size`` is their on-screen
  size in pixels. Without normals they are shaded unlit (base colour x vertex colour);
- colours of images are stored as they are in the file (uint8 RGBA); which images are sRGB is
  decided by use (base colour and emissive are sRGB, everything else linear): see
  ``Model.srgb_images()``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .animation_data import Animation, MorphTargets, Skin  # noqa: F401  (re-exported with the model)
from .model_nodes import CameraDef, Light, MeshInstance, Node  # noqa: F401  (re-exported with the model)

# Shader permutation names a material can turn on (the renderer maps them to WGSL defines).
FEATURE_BASE_COLOR_MAP = "BASE_COLOR_MAP"
FEATURE_METAL_ROUGH_MAP = "METAL_ROUGH_MAP"
FEATURE_NORMAL_MAP = "NORMAL_MAP"
FEATURE_OCCLUSION_MAP = "OCCLUSION_MAP"
FEATURE_EMISSIVE = "EMISSIVE"
FEATURE_ALPHA_MASK = "ALPHA_MASK"
FEATURE_VERTEX_COLOR = "VERTEX_COLOR"
FEATURE_TEXTURE_TRANSFORM = "TEXTURE_TRANSFORM"
FEATURE_UV1 = "UV1"
FEATURE_TANGENTS = "TANGENTS"
FEATURE_DOUBLE_SIDED = "DOUBLE_SIDED"
FEATURE_UNLIT = "UNLIT"
# A texture of the material has a glTF sampler other than repeat + trilinear (its wrap and filters are emulated
# in the shader; set by the renderer, which holds the model's samplers: render/extraction/materials.py).
FEATURE_SAMPLER_STATE = "SAMPLER_STATE"
# PBR extensions (benzin.scene.material_ext). The first four are shaded by the deferred lighting (their
# per-pixel values ride in the G-buffer's extension target); TRANSMISSION materials are drawn by the
# forward transmission pass over the lit opaque image (docs/rendering.md "Material extensions").
FEATURE_CLEARCOAT = "CLEARCOAT"
FEATURE_SHEEN = "SHEEN"
FEATURE_SPECULAR = "SPECULAR"
FEATURE_IRIDESCENCE = "IRIDESCENCE"
FEATURE_ANISOTROPY = "ANISOTROPY"
FEATURE_DIFFUSE_TRANSMISSION = "DIFFUSE_TRANSMISSION"
FEATURE_IOR = "IOR"  # a non-default KHR_materials_ior (factor only)
FEATURE_TRANSMISSION = "TRANSMISSION"
FEATURE_VOLUME = "VOLUME"
FEATURE_DISPERSION = "DISPERSION"
DEFERRED_EXT_FEATURES = frozenset({FEATURE_CLEARCOAT, FEATURE_SHEEN, FEATURE_SPECULAR, FEATURE_IRIDESCENCE,
                                   FEATURE_IOR, FEATURE_ANISOTROPY, FEATURE_DIFFUSE_TRANSMISSION})
EXT_FEATURES = DEFERRED_EXT_FEATURES | {FEATURE_TRANSMISSION, FEATURE_VOLUME, FEATURE_DISPERSION}

# Primitive.mode values and how many indices make one element of each.
MODE_TRIANGLES = "triangles"
MODE_LINES = "lines"
MODE_POINTS = "points"
INDICES_PER_ELEMENT = {MODE_TRIANGLES: 3, MODE_LINES: 2, MODE_POINTS: 1}


@dataclass
class Sampler:
    """A glTF sampler, in WebGPU terms."""

    wrap_s: str = "repeat"  # "repeat" | "clamp-to-edge" | "mirror-repeat"
    wrap_t: str = "repeat"
    mag_filter: str = "linear"  # "nearest" | "linear"
    min_filter: str = "linear"
    mipmap_filter: str = "linear"  # glTF default (no minFilter) is trilinear, as the Sample Viewer does
    use_mipmaps: bool = True  # False for minFilter NEAREST/LINEAR without a mip mode

    def key(self):
        return (self.wrap_s, self.wrap_t, self.mag_filter, self.min_filter, self.mipmap_filter, self.use_mipmaps)


@dataclass
class Image:
    """A decoded image: ``pixels`` is (H, W, 4) uint8 RGBA."""

    name: str
    pixels: np.ndarray
    source: str = ""  # file path, "data-uri" or "bufferView N" — for error messages and stats


@dataclass
class TextureRef:
    """A material's use of an image through a sampler (glTF textureInfo)."""

    image: int  # index into Model.images
    sampler: int = -1  # index into Model.samplers; -1 = default sampler
    texcoord: int = 0  # 0 or 1
    # KHR_texture_transform as a 3x3 float64 uv matrix (uv' = M @ [u, v, 1]); None = identity.
    transform: np.ndarray | None = None
    scale: float = 1.0  # normalTexture.scale / occlusionTexture.strength


@dataclass
class Material:
    """A glTF metallic-roughness material (with the extensions benzin supports)."""

    name: str = "default"
    base_color_factor: tuple = (1.0, 1.0, 1.0, 1.0)  # linear RGBA
    base_color_texture: TextureRef | None = None
    metallic_factor: float = 1.0
    roughness_factor: float = 1.0
    metallic_roughness_texture: TextureRef | None = None  # G = roughness, B = metallic
    normal_texture: TextureRef | None = None  # scale in TextureRef.scale
    occlusion_texture: TextureRef | None = None  # strength in TextureRef.scale
    emissive_factor: tuple = (0.0, 0.0, 0.0)
    emissive_texture: TextureRef | None = None
    emissive_strength: float = 1.0  # KHR_materials_emissive_strength
    alpha_mode: str = "OPAQUE"  # "OPAQUE" | "MASK" | "BLEND"
    alpha_cutoff: float = 0.5
    double_sided: bool = False
    unlit: bool = False  # KHR_materials_unlit
    # PBR extensions (benzin.scene.material_ext; None: absent)
    ior: float = 1.5  # KHR_materials_ior
    clearcoat: object = None
    sheen: object = None
    specular: object = None
    transmission: object = None
    volume: object = None  # with transmission or diffuse transmission (the spec: volume needs one of them)
    iridescence: object = None
    anisotropy: object = None  # KHR_materials_anisotropy (needs the tangent frame: TANGENT or generated)
    diffuse_transmission: object = None  # KHR_materials_diffuse_transmission
    dispersion: float = 0.0  # KHR_materials_dispersion (with volume)

    def textures(self):
        """(slot name, TextureRef) for each texture the material uses."""
        slots = (
            ("base_color", self.base_color_texture),
            ("metallic_roughness", self.metallic_roughness_texture),
            ("normal", self.normal_texture),
            ("occlusion", self.occlusion_texture),
            ("emissive", self.emissive_texture),
        )
        return [(name, ref) for name, ref in slots if ref is not None]

    def features(self, primitive: Primitive | None = None) -> frozenset:
        """The shader permutation features this material (drawn on ``primitive``) needs."""
        f = set()
        if self.base_color_texture is not None:
            f.add(FEATURE_BASE_COLOR_MAP)
        if self.metallic_roughness_texture is not None:
            f.add(FEATURE_METAL_ROUGH_MAP)
        if self.normal_texture is not None:
            f.add(FEATURE_NORMAL_MAP)
            if primitive is not None and primitive.tangents is not None:
                f.add(FEATURE_TANGENTS)
        if self.occlusion_texture is not None:
            f.add(FEATURE_OCCLUSION_MAP)
        if self.emissive_texture is not None or any(c > 0 for c in self.emissive_factor):
            f.add(FEATURE_EMISSIVE)
        if self.alpha_mode == "MASK":
            f.add(FEATURE_ALPHA_MASK)
        if self.double_sided:
            f.add(FEATURE_DOUBLE_SIDED)
        if self.unlit:
            f.add(FEATURE_UNLIT)
        refs = [r for _, r in self.textures()]
        if any(r.transform is not None for r in refs):
            f.add(FEATURE_TEXTURE_TRANSFORM)
        if any(r.texcoord == 1 for r in refs):
            f.add(FEATURE_UV1)
        if primitive is not None and primitive.colors is not None:
            f.add(FEATURE_VERTEX_COLOR)
        f |= self._ext_features(primitive)
        return frozenset(f)

    def _ext_features(self, primitive) -> set:
        from .material_ext import ext_texture_refs

        f = set()
        if self.unlit:
            return f  # KHR_materials_unlit ignores every lobe
        for name, ext in ((FEATURE_CLEARCOAT, self.clearcoat), (FEATURE_SHEEN, self.sheen),
                          (FEATURE_SPECULAR, self.specular), (FEATURE_IRIDESCENCE, self.iridescence),
                          (FEATURE_TRANSMISSION, self.transmission), (FEATURE_ANISOTROPY, self.anisotropy),
                          (FEATURE_DIFFUSE_TRANSMISSION, self.diffuse_transmission)):
            if ext is not None:
                f.add(name)
        if self.ior != 1.5:
            f.add(FEATURE_IOR)
        if self.transmission is not None and self.volume is not None:
            f.add(FEATURE_VOLUME)
            if self.dispersion > 0:
                f.add(FEATURE_DISPERSION)
        refs = [r for r in ext_texture_refs(self) if r is not None]
        if any(r.transform is not None for r in refs):
            f.add(FEATURE_TEXTURE_TRANSFORM)
        if any(r.texcoord == 1 for r in refs):
            f.add(FEATURE_UV1)
        cc_normal = self.clearcoat is not None and self.clearcoat.normal_texture is not None
        if (cc_normal or self.anisotropy is not None) and primitive is not None and primitive.tangents is not None:
            f.add(FEATURE_TANGENTS)
        return f


@dataclass
class Primitive:
    """One indexed triangle, line or point list with one material (see ``mode``)."""

    positions: np.ndarray  # (N, 3) float32
    indices: np.ndarray  # (M,) uint32, M a multiple of INDICES_PER_ELEMENT[mode]
    normals: np.ndarray | None = None  # (N, 3) float32; triangles always have them (flat when the file has none)
    tangents: np.ndarray | None = None  # (N, 4) float32, w = handedness
    texcoord0: np.ndarray | None = None  # (N, 2) float32
    texcoord1: np.ndarray | None = None  # (N, 2) float32
    colors: np.ndarray | None = None  # (N, 4) float32 linear RGBA (COLOR_0)
    material: int = -1  # index into Model.materials; -1 = the default material
    mode: str = MODE_TRIANGLES  # MODE_TRIANGLES | MODE_LINES | MODE_POINTS
    # On-screen size in pixels: point diameter ("points") or line width ("lines"); unused by triangles.
    # glTF has no such property, so its points and lines are 1 pixel.
    size: float = 1.0
    # Deformation inputs (benzin.scene.animation_data; contract in docs/animation.md):
    joints: np.ndarray | None = None  # (N, 4 or 8) uint16, indices into the node's Skin.joints
    joint_weights: np.ndarray | None = None  # (N, 4 or 8) float32, each row sums to 1
    morph: MorphTargets | None = None
    flat_normals: bool = False  # normals were generated flat (no NORMAL): recompute them after deforming
    # KHR_materials_variants: {variant index: material index, -1: the file's default} (Model.variants names them)
    variants: dict | None = None

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def element_count(self) -> int:
        """Triangles, line segments or points, by ``mode``."""
        return int(self.indices.shape[0] // INDICES_PER_ELEMENT[self.mode])

    @property
    def triangle_count(self) -> int:
        return self.element_count if self.mode == MODE_TRIANGLES else 0

    def bounds(self):
        return self.positions.min(axis=0).astype(np.float64), self.positions.max(axis=0).astype(np.float64)


@dataclass
class Mesh:
    name: str
    primitives: list
    morph_weights: np.ndarray | None = None  # (T,) float64 default weights of its morph targets


@dataclass
class Model:
    """A loaded file: meshes, materials and the flattened scene graph of its chosen scene."""

    path: str
    meshes: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    images: list = field(default_factory=list)  # Image, or None where a file's image could not be decoded
    samplers: list = field(default_factory=list)
    nodes: list = field(default_factory=list)
    instances: list = field(default_factory=list)
    lights: list = field(default_factory=list)  # Light
    light_nodes: list = field(default_factory=list)  # (light index, node index) pairs
    cameras: list = field(default_factory=list)  # CameraDef, or None for a camera ignored as unusable
    camera_nodes: list = field(default_factory=list)  # (camera index, node index) pairs
    extensions_used: list = field(default_factory=list)
    scenes: list = field(default_factory=list)  # scene names; the loaded one is `scene`
    scene: int = 0
    tangents_generated: int = 0  # primitives whose tangents the importer generated
    texture_count: int = 0  # glTF /textures entries (for stats; materials reference images)
    warnings: list = field(default_factory=list)  # messages of warnings raised while loading
    skins: list = field(default_factory=list)  # Skin
    animations: list = field(default_factory=list)  # Animation
    variants: list = field(default_factory=list)  # KHR_materials_variants names (Model.with_variant)

    def with_variant(self, name):
        """A copy drawn with the KHR_materials_variants variant ``name`` (None: the file's default
        materials); shares every array with this model (benzin.scene.variants)."""
        from .variants import with_variant

        return with_variant(self, name)

    @property
    def triangle_count(self) -> int:
        """Triangles drawn, counting every instance."""
        return self.element_counts()[MODE_TRIANGLES]

    def element_counts(self) -> dict:
        """{mode: triangles / line segments / points drawn}, counting every instance (an
        EXT_mesh_gpu_instancing MeshInstance counts its ``count`` placements)."""
        uses = np.bincount(np.fromiter((i.mesh for i in self.instances), np.int64),
                           weights=np.fromiter((i.count for i in self.instances), np.float64),
                           minlength=len(self.meshes))
        out = dict.fromkeys(INDICES_PER_ELEMENT, 0)
        for mesh, n in zip(self.meshes, uses):
            for p in mesh.primitives:
                out[p.mode] += p.element_count * int(n)
        return out

    @property
    def instance_count(self) -> int:
        """Placements of meshes (EXT_mesh_gpu_instancing instances counted one by one)."""
        return int(sum(i.count for i in self.instances))

    @property
    def unique_triangle_count(self) -> int:
        return int(sum(p.triangle_count for m in self.meshes for p in m.primitives))

    def bounds(self):
        """World-space (min, max) over all instances, float64; ((0,0,0),(0,0,0)) when empty.

        Vectorised per mesh: the box (centre c, half extent e) moved by M is centred at M·c with half
        extent |M3|·e, so 100k placements cost a few numpy calls, not 100k Python iterations.
        """
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        placements = {}  # mesh -> its placements' matrices, gathered so each mesh is one batch
        for inst in self.instances:
            placements.setdefault(inst.mesh, []).append(inst.matrices())
        for mesh, parts in placements.items():
            boxes = [p.bounds() for p in self.meshes[mesh].primitives if p.vertex_count]
            if not boxes:
                continue
            bmin, bmax = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
            c, e = (bmin + bmax) / 2, (bmax - bmin) / 2
            mats = np.concatenate(parts) if len(parts) > 1 else parts[0]
            for start in range(0, len(mats), 1 << 16):  # bounded temporaries for millions of instances
                m = mats[start:start + (1 << 16)]
                center = m[:, :3, :3] @ c + m[:, :3, 3]
                half = np.abs(m[:, :3, :3]) @ e
                lo = np.minimum(lo, (center - half).min(axis=0))
                hi = np.maximum(hi, (center + half).max(axis=0))
        if not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)):
            return np.zeros(3), np.zeros(3)
        return lo, hi

    def srgb_images(self) -> set:
        """Indices of images used as base colour or emissive (sampled as sRGB)."""
        out = set()
        for m in self.materials:
            for ref in (m.base_color_texture, m.emissive_texture):
                if ref is not None:
                    out.add(ref.image)
        return out

    def material_for(self, primitive: Primitive) -> Material:
        if 0 <= primitive.material < len(self.materials):
            return self.materials[primitive.material]
        return DEFAULT_MATERIAL


DEFAULT_MATERIAL = Material(name="default", metallic_factor=1.0, roughness_factor=1.0)


def plain_material(name: str = "plain", unlit: bool = False) -> Material:
    """The material of inputs that carry none (arrays, trimesh geometry without visuals).

    A white dielectric of medium roughness: glTF's default material (a rough white metal) would show
    almost nothing but the environment's reflection. A new instance each call, so edits stay local.
    """
    return Material(name=name, metallic_factor=0.0, roughness_factor=0.5, unlit=unlit)
