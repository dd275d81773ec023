"""ShadowSystem: per frame, which lights cast, their views and atlas tiles, culled casters, GPU records.

``update(...)`` runs on the CPU before the frame's graph is chosen and returns the frame's
``ShadowFeatures`` (None when nothing casts: then there is no shadow pass, no atlas and no SHADOWS
permutation). It writes:

- ``info`` (uniform ShadowInfo) and ``views`` (storage array<ShadowView>), which the lighting reads;
- ``view_buffer``: one View record per rendered tile (256-byte aligned slots), which the shadow pass
  binds in place of the camera's;
- ``caster_buffer``: the culled draw indices of every tile, concatenated (``render_views`` holds each
  tile's rectangle, View slot and per-batch ranges);
- the ``shadow`` word of the shadowed lights' records in the light buffer (first view; NO_SHADOW none),
  patched in place: only assignments that changed are written, all of them after a rewrite.

A still frame plans, packs and uploads nothing: ``update`` returns the last frame's features while
its inputs are equal (the shadow settings, the sun, the camera, the image size, the draws and their
bounds, the light records' version; ``_inputs_key``). When they differ everything is planned again,
but each buffer is written only when its bytes changed (a camera moving under local lights alone
rewrites their camera-relative ``views`` only: their tiles, casters and render views stay).

Atlas layout: the sun's cascades (2 x 2 tiles of ``resolution``, fewer when fewer are used) on the
left, the local lights' square of ``atlas`` texels on the right (only when a local light casts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...gpu.buffer import STORAGE, UNIFORM, VERTEX as VERTEX_USAGE, grow_buffer
from ..extraction.lights import COLOR, RANGE, SHADOW, SPOT_INDEX, cull_radius
from ..frame_keys import snapshot
from ..gpu_structs import DRAW, LIGHT, NO_SHADOW, NO_SPOT, SHADOW_INFO, SHADOW_VIEW, VIEW
from ..uniforms import camera_projection, pack_view
from . import culling
from .atlas import Atlas
from .cascades import fit_cascades, visible_draws_depth_range
from .local import choose_lights, influence_radius, light_views, screen_coverage, tile_size
from .views import CUBE, light_from_camera_view

VIEW_STRIDE = 512  # View records at 256-byte aligned offsets (minUniformBufferOffsetAlignment)
MAX_TAN = 10.0  # slope bias and receiver-plane gradients stop growing beyond ~84 degrees


@dataclass(frozen=True)
class ShadowFeatures:
    """What the frame's graph depends on (the plan cache key part): atlas size and the filter's permutation."""

    atlas: tuple  # (width, height) texels
    pcss: bool
    # (material features, BLEND) of the caster batches, sorted: the shadow pass declares each one's caster
    # permutation with the plan (describe() lists it), not only when first drawn
    casters: tuple = ()

    def defines(self) -> dict:
        return {"SHADOWS": 1, **({"SHADOW_PCSS": 1, "SHADOW_RAW": 1} if self.pcss else {})}


@dataclass
class RenderView:
    """One tile the shadow pass draws: its atlas rectangle, its View slot, its casters per batch."""

    rect: tuple  # x, y, w, h texels
    slot: int
    ranges: list  # [(batch, first index into the caster list, count)]


# Casters (all tiles) up to which the shadow pass takes their draw records as a per-instance vertex buffer
# (render/vertex_fetch.py): 8 MiB of records; a larger list is pulled through the 4-byte caster ids.
MAX_FETCHED_CASTERS = 65536


class ShadowSystem:
    def __init__(self, device):
        self.device = device
        self.info = None
        self.views = None
        self.view_buffer = None
        self.caster_buffer = None
        # With the scene's vertex fetch (render/vertex_fetch.py): the casters' draw records in caster-list order,
        # the shadow pass's per-instance vertex buffer (no per-lane load of the record through the list)
        self.caster_records = None
        self.records_fetched = False
        self.render_views = []
        self.shadow_views = []  # the frame's ShadowViews (CPU), sun cascades first
        self.cascades = 0
        self.local_lights = []  # light-buffer indices shadowed this frame
        self.features = None
        self._bounds_key = None
        self._bounds = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        self._cull = {}
        self._assigned = {}  # light index -> value written into its record's shadow field
        self._lights_version = None
        self._sun_direction = np.array([0.0, -1.0, 0.0])
        self._scene_far = 0.0  # the scene's farthest view depth this frame
        self._seen, self._seen_key = None, None  # the visible depth range and what it was computed for
        self._frame_key, self._held = None, None  # the last planned frame's inputs (_inputs_key)
        self._written = {}  # buffer attribute -> the bytes last written into it

    # --- per frame -------------------------------------------------------------------------------
    def update(self, settings, scene, lights, camera, size, sun) -> ShadowFeatures | None:
        """Plan this frame's shadows; ``sun`` is the frame's Sun (direction, intensity, shadow)."""
        s = settings.shadow
        mode = settings.shadows
        sun_casts = bool(sun.shadow) and sun.intensity > 0
        local_may = mode == "all" and lights.count > 0 and (s.important_lights > 0
                                                              or bool(lights.entity_wants_shadow.any()))
        if mode == "none" or not (sun_casts or local_may) or not scene.draw_count:
            return self._no_shadows(lights)  # decided before any bounds or camera work: most frames
        inputs = self._inputs_key(settings, scene, lights, camera, size, sun)
        if inputs is not None and inputs == self._frame_key:
            return self.features  # a still frame: nothing to plan, pack or upload
        self._frame_key = inputs
        batches = culling.caster_batches(scene.batches)
        views, local = [], []
        if batches:
            centres, half, _ = self._draw_bounds(scene)
            bounds = culling.scene_bounds(centres, half)
            cam_view = np.asarray(camera.view_from_world, np.float64)
            cam_proj = camera_projection(camera, size[0] / size[1])
            guard = s.radius * (4 if s.filter == "pcss" else 1) + 2
            self._sun_direction = np.asarray(sun.direction, np.float64)
            znear = getattr(camera, "znear", 0.0)
            key = (cam_view.tobytes(), np.asarray(cam_proj).tobytes(), znear, self._bounds_key)
            if key != self._seen_key:  # a still camera over a still scene: nothing to redo
                self._seen = visible_draws_depth_range(cam_view, cam_proj, znear, *self._bounds)
                self._seen_key = key
            seen = self._seen
            self._scene_far = seen[1] if seen else 0.0
            if sun_casts and np.linalg.norm(self._sun_direction) > 0 and seen:
                views = fit_cascades(cam_view, cam_proj, znear, self._sun_direction, *bounds, s, guard, seen)
            if mode == "all" and lights.count:
                local = self._local_views(lights, bounds, cam_view, cam_proj, size, s, guard, settings.light_cutoff)
        if not views and not local:
            return self._no_shadows(lights)
        self.cascades = len(views)
        atlas = self._layout(views, local, s)
        self.shadow_views = views + [v for _, vs in local for v in vs]
        self.local_lights = [i for i, _ in local]
        self._write(settings, camera, scene, lights, atlas)
        casters = tuple(sorted({(b.features, b.blend) for b in batches}, key=lambda fb: (sorted(fb[0]), fb[1])))
        self.features = ShadowFeatures(atlas, s.filter == "pcss", casters)
        return self.features

    def _inputs_key(self, settings, scene, lights, camera, size, sun):
        """Everything a frame's shadow records are made of (None: not comparable, plan again). The
        draw boxes are held while keyed, so their id cannot be reused by another array."""
        cam = snapshot(camera)
        if cam is None:
            return None
        lo = scene.draw_bounds()[0]  # a view of the cached boxes, made again each call: key their array
        self._held = lo.base if lo.base is not None else lo
        return (snapshot(settings.shadow), settings.shadows, settings.light_cutoff, snapshot(sun), cam, tuple(size),
                scene.structure_version, scene.draws_version, scene.draw_count, id(self._held), scene.vertex_fetch,
                lights.version, lights.count, id(lights.buffer))

    def _draw_bounds(self, scene):
        lo, hi = scene.draw_bounds()  # cached there until a pose moves (posed boxes of deformed draws)
        key = (scene.structure_version, scene.draws_version, id(lo.base if lo.base is not None else lo))
        if key != self._bounds_key:
            self._bounds = culling.draw_bounds(lo, hi, scene.draw_world, scene.draw_count)
            self._bounds_key, self._cull = key, {}
        return self._bounds

    def _local_views(self, lights, bounds, cam_view, cam_proj, size, s, guard, cutoff) -> list:
        # (n, 12) float32 columns (extraction/lights.py); the arrays' lights only when the N most important
        # may pick them (a million-light array costs nothing per frame otherwise)
        rec, pos, wants = lights.shadow_candidates(arrays=s.important_lights > 0)
        brightness = rec[:, COLOR].astype(np.float64).max(axis=1)
        radius = influence_radius(cull_radius(brightness, rec[:, RANGE], cutoff), pos, *bounds)
        coverage = screen_coverage(pos, radius, cam_view, cam_proj)
        chosen = choose_lights(wants, coverage, brightness, s.important_lights, s.max_lights)
        spot = rec.view(np.uint32)[:, SPOT_INDEX]
        out = []
        for i in chosen:
            tile = tile_size(coverage[i], max(size), s.atlas)
            cone = lights.entity_spots[spot[i]] if spot[i] != NO_SPOT else None
            out.append((i, light_views(cone, pos[i], i, radius[i], tile, guard)))
        return out

    def _layout(self, views, local, s):
        """Place every tile; returns the atlas size (width, height). Local lights that find no room drop out."""
        res = s.resolution
        cw = res * min(len(views), 2) if views else 0
        ch = res * ((len(views) + 1) // 2) if views else 0
        for k, v in enumerate(views):
            v.tile, v.rect = res, ((k % 2) * res, (k // 2) * res, res, res)
        if not local:
            return (cw, ch)
        side = s.atlas
        limit = int(self.device.limits.get("max-texture-dimension-2d", 8192))
        side = min(side, limit - cw) if limit > cw else side
        tiles = [(li, v) for li, (_, vs) in enumerate(local) for v in vs if v.kind != CUBE]
        atlas = Atlas(side, side)
        dropped = set()
        while True:
            atlas = Atlas(side, side)
            placed = {}
            for li, v in sorted(tiles, key=lambda t: (-t[1].tile, t[0])):
                xy = atlas.allocate(v.tile)
                if xy is None:
                    break
                placed[id(v)] = xy
            else:
                break
            if all(v.tile <= 64 for _, v in tiles):  # the smallest: drop the least important light
                last = max(li for li, _ in tiles)
                dropped.add(last)
                tiles = [t for t in tiles if t[0] != last]
                continue
            for _, v in tiles:
                v.tile = max(v.tile // 2, 64)
        for _, v in tiles:
            x, y = placed[id(v)]
            v.rect = (cw + x, y, v.tile, v.tile)
        local[:] = [entry for li, entry in enumerate(local) if li not in dropped]
        return (cw + side, max(ch, side))

    # --- GPU records ---------------------------------------------------------------------------
    def _write(self, settings, camera, scene, lights, atlas):
        s = settings.shadow
        camera_view = np.asarray(camera.view_from_world, np.float64)
        aw, ah = atlas
        rec = SHADOW_VIEW.zeros(len(self.shadow_views))
        render, casters, first_of_light = [], [], {}
        caster_mask = np.zeros(len(self._bounds[2]), bool)
        for b in culling.caster_batches(scene.batches):
            caster_mask[b.first_draw:b.first_draw + b.count] = True
        batches = culling.caster_batches(scene.batches)
        offset = 0
        for k, v in enumerate(self.shadow_views):
            r = rec[k]
            r["light_from_view"] = light_from_camera_view(v.light_from_world, camera_view).T
            x, y, w, h = v.rect
            r["rect"] = (x / aw, y / ah, w / aw, h / ah)
            r["scale"] = (v.clip_from_light[0, 0], v.clip_from_light[1, 1])
            r["near"], r["far"], r["kind"], r["tile"] = v.near, v.far, v.kind, v.tile
            r["texel"] = v.texel() if v.tile else 0.0
            if v.light >= 0:
                first_of_light.setdefault(v.light, k)
            if v.kind == CUBE:
                continue
            ranges, idx = self._culled(v, batches, caster_mask)
            render.append(RenderView(v.rect, len(render), [(b, first + offset, n) for b, first, n in ranges]))
            casters.append(idx)
            offset += len(idx)
        info = SHADOW_INFO.zeros()
        splits = np.full(4, 0.0)
        splits[:self.cascades] = [v.split for v in self.shadow_views[:self.cascades]]
        info["splits"] = splits
        if self.cascades:
            d = -self._sun_direction / np.linalg.norm(self._sun_direction)
            info["sun_dir"] = np.asarray(camera.view_from_world, np.float64)[:3, :3] @ d
        info["cascades"] = self.cascades
        info["bias"] = (s.bias, s.slope_bias, s.normal_bias, MAX_TAN)
        info["kernel"] = (s.radius, s.taps, np.tan(np.radians(s.sun_angle) / 2), s.light_radius)
        info["atlas"] = (aw, ah, 1.0 / aw, 1.0 / ah)
        # Sun shadows fade out over the last 10% before ``distance`` when it cuts the scene short (else
        # the cascades reach past the scene's far end and nothing fades).
        far = splits[max(self.cascades - 1, 0)]
        fade = (far * 0.9, far) if 0 < s.distance < self._scene_far else (3e38, 3e38)
        info["fade"] = (*fade, 32.0, 0.0)
        self._put("info", info, UNIFORM, "shadow info", SHADOW_INFO.size)
        self._put("views", rec, STORAGE, "shadow views", SHADOW_VIEW.size)
        self._write_render_views(render)
        ids = np.concatenate(casters) if casters else np.zeros(0, np.uint32)
        self._put("caster_buffer", ids, STORAGE, "shadow casters", 16)
        # (32x the caster list's bytes: past MAX_FETCHED_CASTERS the pass pulls through the list instead)
        self.records_fetched = bool(scene.vertex_fetch) and len(ids) <= MAX_FETCHED_CASTERS
        if self.records_fetched:  # the draws' own mirror (the records the draw buffer holds), rows as raw bytes
            rows = np.take(scene.draw_records().view(np.dtype((np.void, DRAW.size))), ids)
            self._put("caster_records", rows, VERTEX_USAGE, "shadow caster records", DRAW.size)
        self.render_views = render
        self._patch_lights(lights, dict(first_of_light))

    def _write_render_views(self, render):
        data = np.zeros(max(len(render), 1) * VIEW_STRIDE, np.uint8)
        drawn = [v for v in self.shadow_views if v.kind != CUBE]
        for k, v in enumerate(drawn):
            light_from_world, clip = v.render_view()
            data[k * VIEW_STRIDE:k * VIEW_STRIDE + VIEW.size] = pack_view(
                light_from_world, clip, (v.tile, v.tile), near=v.near).reshape(1).view(np.uint8)
        self._put("view_buffer", data, UNIFORM, "shadow views (render)", data.nbytes)

    def _put(self, attr: str, data, usage, label: str, min_size: int):
        """Write ``data`` into the buffer ``attr`` (grown to hold it) unless it holds these bytes already."""
        old = getattr(self, attr)
        buf = grow_buffer(old, self.device, max(data.nbytes, min_size), usage, label)
        setattr(self, attr, buf)
        raw = data.tobytes()
        if buf is not old or self._written.get(attr) != raw:
            if data.nbytes:
                buf.write(data)
            self._written[attr] = raw

    def _culled(self, view, batches, caster_mask):
        key = (view.planes.tobytes() if view.planes is not None else b"", repr(view.reach))
        hit = self._cull.get(key)
        if hit is None:
            centres, _, radii = self._bounds
            hit = self._cull[key] = culling.draw_ranges(culling.visible(view, centres, radii) & caster_mask, batches)
        return hit

    def _patch_lights(self, lights, assigned: dict):
        """Write the shadow word (its first view, or NO_SHADOW) of the records whose assignment changed; after
        any upload (a new ``lights.version``) every record assigned before or now, since an upload does not
        rewrite every record (the GPU position split and a clean entity segment keep their shadow words)."""
        if lights.buffer is None:
            self._assigned = {}
            return
        fresh = lights.version != self._lights_version
        old = self._assigned
        field = SHADOW * 4  # the record's shadow word (extraction/lights.py columns)
        for i in set(old) | set(assigned):
            value = assigned.get(i, NO_SHADOW)
            if i < lights.count and (fresh or old.get(i, NO_SHADOW) != value):
                lights.buffer.write(np.array([value], np.uint32), offset=i * LIGHT.size + field)
        self._assigned, self._lights_version = assigned, lights.version

    def _no_shadows(self, lights):
        self._frame_key = None
        if self._assigned:  # records still name tiles (a rewritten buffer holds none: lights.py writes 0)
            self._patch_lights(lights, {})
        self.render_views, self.shadow_views, self.local_lights = [], [], []
        self.cascades, self.features = 0, None
        return None

    def summary(self) -> str:
        """One line for ``Renderer.describe()``."""
        if self.features is None:
            return "shadows: none (no light casts: no shadow pass, atlas or SHADOWS permutation)"
        w, h = self.features.atlas
        drawn = sum(n for v in self.render_views for _, _, n in v.ranges)
        return (f"shadows: sun {self.cascades} cascade(s), {len(self.local_lights)} local light(s), "
                f"{len(self.render_views)} tiles in a {w}x{h} atlas, {drawn:,} caster instances drawn, "
                f"{'PCSS' if self.features.pcss else 'PCF'}")

    def release(self):
        for b in (self.info, self.views, self.view_buffer, self.caster_buffer, self.caster_records):
            if b is not None:
                b.destroy()
        self.info = self.views = self.view_buffer = self.caster_buffer = self.caster_records = None
        self._frame_key, self._held, self._written = None, None, {}
