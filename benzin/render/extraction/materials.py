"""The material table: every model's materials as GPU records, their textures in the descriptor pools.

Textures are resized to power-of-two sides (at most ``max_texture_size``) before upload so that all
images of a scene share a handful of pool shapes: the descriptor manager's pool count is bounded by
the sampled-texture limit (16 on OpenGL), and pools are keyed by exact size. UV-space sampling is
unchanged by the resize (uv is normalised). Base colour and emissive images go to sRGB pools
(decoded to linear by the sampler), the rest to linear pools.

KHR_animation_pointer: an entity whose Pose animates material properties gets its own rows (copies of
its model's animated materials, after all models' rows; ``begin_poses``/``add_pose``/``end_poses`` at
each scene rebuild), rewritten by ``update_poses()`` (one buffer write per moved pose) with the pose's
values (scene/pose_pointers.py); its draws index them instead of the model's.
"""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import STORAGE, Buffer
from ...gpu.descriptors import DescriptorManager
from ...scene.material_ext import ext_texture_refs
from ...scene.model import DEFAULT_MATERIAL
from ...workers import thread_map
from ...scene.pose_pointers import animated_materials, posed_material
from .material_ext import ext_record, ext_slot_srgb, ext_table
from .material_window import MaterialWindows
from .orm_pack import packed_key, packed_pixels
from .texture_levels import texture_chain
from ..gpu_structs import (
    MATERIAL, MATERIAL_FLAG_BLEND, MATERIAL_FLAG_DOUBLE_SIDED, MATERIAL_FLAG_MASK, MATERIAL_FLAG_UNLIT, NO_TEXTURE,
)

SLOTS = ("base_color", "metallic_roughness", "normal", "occlusion", "emissive")


WRAP_CODES = {"repeat": 0, "clamp-to-edge": 1, "mirror-repeat": 2}


def sampler_bits(refs, samplers) -> int:
    """The glTF sampler of each texture slot packed 6 bits a slot: wrap S, wrap T (2 bits each:
    repeat / clamp-to-edge / mirrored-repeat), magFilter NEAREST, a minFilter without mipmaps."""
    bits = 0
    for slot, ref in enumerate(refs):
        if ref is None or not (0 <= ref.sampler < len(samplers)):
            continue  # no sampler: glTF's default (repeat, trilinear)
        smp = samplers[ref.sampler]
        code = (WRAP_CODES.get(smp.wrap_s, 0) | (WRAP_CODES.get(smp.wrap_t, 0) << 2)
                | (16 if smp.mag_filter == "nearest" else 0) | (0 if smp.use_mipmaps else 32))
        bits |= code << (6 * slot)
    return bits


def uses_sampler_state(mat, samplers) -> bool:
    """Whether a texture of ``mat`` (core or KHR_materials_*) needs the shader's sampler emulation
    (FEATURE_SAMPLER_STATE): left out otherwise, since CPU rasterizers pay for its code on every pixel."""
    refs = [ref for _, ref in mat.textures()] + [ref for ref in ext_texture_refs(mat) if ref is not None]
    return any(sampler_bits([ref], samplers) != 0 for ref in refs)


def _uv_rows(ref):
    """The 2x3 affine uv transform of a texture slot as two vec4 rows."""
    rows = np.zeros((2, 4), np.float32)
    m = np.eye(3) if ref is None or ref.transform is None else np.asarray(ref.transform, dtype=np.float64)
    rows[0, :3] = m[0]
    rows[1, :3] = m[1]
    return rows


class MaterialTable:
    def __init__(self, device, max_texture_size: int = 2048):
        self.device = device
        self.descriptors = DescriptorManager.for_device(device)
        self.max_texture_size = min(max_texture_size, device.limits.get("max-texture-dimension-2d", 8192))
        self._default = self._record(DEFAULT_MATERIAL, [NO_TEXTURE] * 5)  # row 0: the default material
        self._model_records = {}  # model uid -> its material records
        self._model_ext = {}  # model uid -> its MATERIAL_EXT rows (parallel to the records)
        self._core_ids = {}  # model uid -> per material, the texture ids of the five core slots
        self.ext_buffer = None
        self.base = {}  # model uid -> index of its first material
        self.handles = {}  # model uid -> list of descriptor handles (freed with the model)
        self.buffer = None
        self.windows = MaterialWindows(device, self.descriptors)  # the rows again, as uniform windows
        self._dirty = True
        self._models = {}  # model uid -> Model (the posed rows copy its materials)
        self._poses = {}  # id(pose) -> [pose, model uid, {material index: row offset in its block}, version]
        self._pose_base = {}  # id(pose) -> first row of its block
        self._next_poses = None

    def add_model(self, uid, model):
        if uid in self._model_records:
            return
        # (pixels, sRGB?) -> texture id: base colour and emissive decode from sRGB, the rest are
        # linear data (glTF 2.0, 3.9.2), so one image used both ways is uploaded twice.
        slots = ("base_color_texture", "metallic_roughness_texture", "normal_texture", "occlusion_texture",
                 "emissive_texture")
        srgb = (True, False, False, False, True)
        # by pixel array: images of one file listing the same source share it (uploaded once)
        wanted = {}  # (id of the pixels, sRGB?) -> pixels, in first-use order
        ext_srgb = ext_slot_srgb()
        for mat in model.materials:
            core = [(getattr(mat, name), is_srgb) for name, is_srgb in zip(slots, srgb)]
            orm = packed_key(mat, model.images)  # occlusion packed into the metal-rough texture (orm_pack.py)
            if orm is not None:
                wanted.setdefault(orm, (model.images[mat.metallic_roughness_texture.image].pixels,
                                        model.images[mat.occlusion_texture.image].pixels))
                core = [c for i, c in enumerate(core) if i not in (1, 3)]  # (their own images are not needed)
            for ref, is_srgb in core + list(zip(ext_texture_refs(mat), ext_srgb)):
                if ref is not None and 0 <= ref.image < len(model.images) and model.images[ref.image] is not None:
                    pixels = model.images[ref.image].pixels
                    wanted.setdefault((id(pixels), is_srgb), pixels)

        def prepare(item):  # resize + the whole mip chain (or the disk cache's): on the worker threads
            key, pixels = item
            if key[0] == "orm":
                return texture_chain(packed_pixels(*pixels), self.max_texture_size, False)
            return texture_chain(pixels, self.max_texture_size, key[1])

        handles, uploaded = [], {}
        items = list(wanted.items())
        for (key, _), (data, fmt, levels) in zip(items, thread_map(prepare, items)):
            handle = self.descriptors.add(data, fmt, generate_mips=True, levels=levels)
            handles.append(handle)
            uploaded[key] = handle.id

        def texture_id(ref, is_srgb):
            if ref is None or not (0 <= ref.image < len(model.images)) or model.images[ref.image] is None:
                return NO_TEXTURE
            return uploaded[(id(model.images[ref.image].pixels), is_srgb)]

        records, ext_rows, core_ids = [], [], []
        for mat in model.materials:
            xids = [texture_id(ref, ext_srgb[i]) for i, ref in enumerate(ext_texture_refs(mat))]
            ext_rows.append(ext_record(mat, xids, lambda refs: sampler_bits(refs, model.samplers), _uv_rows))
            orm = packed_key(mat, model.images)
            ids = [uploaded[orm] if orm is not None and i in (1, 3) else texture_id(getattr(mat, name), is_srgb)
                   for i, (name, is_srgb) in enumerate(zip(slots, srgb))]
            records.append(self._record(mat, ids, model.samplers))
            core_ids.append(ids)
        self._core_ids[uid] = core_ids
        self._model_records[uid] = records
        self._model_ext[uid] = ext_rows
        self._models[uid] = model
        self.handles[uid] = handles
        self._layout()

    def remove_model(self, uid):
        """Free a model's textures (their pool layers are reused) and drop its material rows."""
        if uid not in self._model_records:
            return
        for h in self.handles.pop(uid, []):
            self.descriptors.free(h)
        del self._model_records[uid]
        del self._model_ext[uid]
        del self._core_ids[uid]
        del self._models[uid]
        self._poses = {k: v for k, v in self._poses.items() if v[1] != uid}
        self._layout()

    def slot_pools(self) -> list:
        """Per core slot, the one pool slot every material's texture in it lives in (None: textures in
        several pools, or none): what the slot's sampling call site may be pinned to (gpu/texture_pins.py).
        Posed rows copy their material's ids, so the models' materials cover them."""
        out = []
        for k in range(len(SLOTS)):
            pools = {self.descriptors.pool_of(ids[k]) for rows in self._core_ids.values() for ids in rows
                     if ids[k] != NO_TEXTURE}
            out.append(pools.pop() if len(pools) == 1 and None not in pools else None)
        return out

    def _layout(self):
        self.base = {}
        row = 1
        for uid, records in self._model_records.items():
            self.base[uid] = row
            row += len(records)
        self._pose_base = {}
        for key, (_, _, rows, _) in self._poses.items():
            self._pose_base[key] = row
            row += len(rows)
        self._dirty = True

    @property
    def _records(self):
        model_rows = [r for records in self._model_records.values() for r in records]
        return [self._default] + model_rows + [r for key in self._poses for r in self._pose_records(key)]

    @property
    def _ext_rows(self):
        """MATERIAL_EXT rows in the table's row order (a posed row copies its material's)."""
        model_rows = [r for rows in self._model_ext.values() for r in rows]
        posed = [self._model_ext[uid][m] for _, uid, rows, _ in self._poses.values() for m in rows]
        return [ext_record(DEFAULT_MATERIAL, [], lambda refs: 0, _uv_rows)] + model_rows + posed

    def index_of(self, uid, material_index: int, pose=None) -> int:
        """Row of a model's material in the GPU table (0 = the default material); ``pose``'s own row when
        it animates that material. An index past the model's materials is the default row too, as
        ``Model.material_for`` gives the default material for it (it read another model's row, or past the table)."""
        if material_index < 0 or material_index >= len(self._model_records.get(uid, ())):
            return 0
        entry = self._poses.get(id(pose)) if pose is not None else None
        if entry is not None and material_index in entry[2]:
            return self._pose_base[id(pose)] + entry[2][material_index]
        return self.base[uid] + material_index

    # --- per-pose rows (KHR_animation_pointer) --------------------------------------------------------
    def begin_poses(self):
        self._next_poses = {}

    def add_pose(self, pose, uid):
        """Give ``pose`` rows for the materials its model's animations drive (none: nothing happens)."""
        animated = sorted(animated_materials(pose.rig))
        if animated and id(pose) not in self._next_poses:
            self._next_poses[id(pose)] = [pose, uid, {m: i for i, m in enumerate(animated)}, -1]

    def end_poses(self):
        nxt, self._next_poses = self._next_poses, None
        if [(k, v[1]) for k, v in nxt.items()] != [(k, v[1]) for k, v in self._poses.items()]:
            self._poses = nxt
            self._layout()

    def _pose_records(self, key):
        pose, uid, rows, _ = self._poses[key]
        model, records = self._models[uid], self._model_records[uid]
        out = []
        for m in rows:
            r = records[m]
            ids = [int(x) for x in r["textures0"]] + [int(r["textures1"][0])]
            out.append(self._record(posed_material(model.materials[m], m, pose.pointers), ids, model.samplers))
        self._poses[key][3] = pose.version
        return out

    def update_poses(self) -> int:
        """Rewrite the rows of the poses that moved; returns how many poses were written."""
        if self._dirty or self.buffer is None:
            return 0
        written = 0
        for key, entry in self._poses.items():
            if entry[0].version != entry[3]:
                rec = np.stack(self._pose_records(key))
                self.buffer.write(rec.view(np.uint8).reshape(-1), self._pose_base[key] * MATERIAL.size)
                self.windows.write(rec, self._pose_base[key])
                written += 1
        return written

    @staticmethod
    def _record(mat, ids, samplers=()):
        r = MATERIAL.zeros()
        r["base_color"] = mat.base_color_factor
        r["emissive"] = np.asarray(mat.emissive_factor, np.float64) * mat.emissive_strength
        r["alpha_cutoff"] = mat.alpha_cutoff
        r["metallic"] = mat.metallic_factor
        r["roughness"] = mat.roughness_factor
        r["normal_scale"] = mat.normal_texture.scale if mat.normal_texture else 1.0
        r["occlusion_strength"] = mat.occlusion_texture.scale if mat.occlusion_texture else 1.0
        refs = [mat.base_color_texture, mat.metallic_roughness_texture, mat.normal_texture, mat.occlusion_texture,
                mat.emissive_texture]
        uv1_bits = sum(1 << i for i, ref in enumerate(refs) if ref is not None and ref.texcoord == 1)
        flags = ((MATERIAL_FLAG_DOUBLE_SIDED if mat.double_sided else 0) | (MATERIAL_FLAG_UNLIT if mat.unlit else 0)
                 | (MATERIAL_FLAG_MASK if mat.alpha_mode == "MASK" else 0)
                 | (MATERIAL_FLAG_BLEND if mat.alpha_mode == "BLEND" else 0))
        r["textures0"] = ids[:4]
        r["textures1"] = (ids[4], uv1_bits, flags, sampler_bits(refs, samplers))
        for i, ref in enumerate(refs):
            rows = _uv_rows(ref)
            r[f"uv{i}_0"] = rows[0]
            r[f"uv{i}_1"] = rows[1]
        return r

    def upload(self) -> bool:
        if not self._dirty:
            return False
        table = np.stack(self._records) if len(self._records) > 1 else np.array([self._records[0]])
        if self.buffer is not None:
            self.buffer.destroy()
            self.ext_buffer.destroy()
        self.buffer = Buffer.from_array(self.device, table.view(np.uint8).reshape(-1), STORAGE, "materials")
        self.ext_buffer = Buffer.from_array(self.device, ext_table(self._ext_rows), STORAGE, "material extensions")
        self.windows.upload(table)
        self._dirty = False
        return True

    @property
    def texture_bytes(self) -> int:
        """GPU bytes of this table's textures (RGBA8 with a full mip chain: 4/3 of level 0)."""
        return int(sum(h.width * h.height * 4 * 4 / 3 for hs in self.handles.values() for h in hs))

    @property
    def count(self) -> int:
        return len(self._records)
