"""Environment lighting: an equirect HDR -> radiance cube, GGX-prefiltered specular cube, L2 SH irradiance.

Build order (all recorded into one encoder so a pass graph can own it as "env.cubemap"):
1. compute ``equirect_to_cube``: equirect (rgba16float, filterable on every backend) -> cube mip 0;
2. 2x2 box mips of the cube (compute, env_downsample.wgsl), the source of filtered importance sampling;
3. compute ``prefilter``: one dispatch per specular mip, mip m = perceptual roughness m / (M - 1).
The SH are computed on the CPU in float64 while the source is streamed at full resolution (exact,
no readback); the kept equirect is at most EQUIRECT_MAX_WIDTH wide (prepare.py). See docs/environment.md.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ConfigError
from ...gpu.buffer import UNIFORM, Buffer
from ...gpu.commands import CommandList
from ...gpu.bindings import Group, ShaderLayout, Slot
from ...gpu.pipelines import COMPUTE, ComputePipelineConfig, defines_tuple
from ...gpu.texture import COPY_DST, COPY_SRC, SAMPLED, STORAGE, TARGET, Texture
from .prefilter import MAX_SAMPLES, TABLE_ROWS, mip_sample_counts, sample_table
from .prepare import EQUIRECT_MAX_WIDTH, Equirect, load_equirect, prepare_equirect
from .sh import pack_sh

__all__ = ["EnvironmentMaps", "load_equirect"]

CUBE_FORMAT = "rgba16float"
F16_SAFE_MAX = 65000.0  # below f16's 65504: uploads and shader outputs never overflow to Inf

_CUBE_OUT = dict(view_dimension="2d-array", format=CUBE_FORMAT, visibility=COMPUTE)
_EQUIRECT_GROUP = Group(
    "env_equirect",
    Slot("src", "texture", visibility=COMPUTE),
    Slot("src_sampler", "sampler", visibility=COMPUTE),  # repeat in u (the 0/1 seam), clamp in v (poles)
    Slot("dst", "storage-texture", **_CUBE_OUT),
    Slot("dst_copy", "storage-texture", **_CUBE_OUT),
)
_DOWNSAMPLE_GROUP = Group(
    "env_downsample",
    Slot("src", "texture", view_dimension="cube", visibility=COMPUTE),
    Slot("src_sampler", "sampler", visibility=COMPUTE),  # linear, clamp
    Slot("dst", "storage-texture", **_CUBE_OUT),
    Slot("dst_copy", "storage-texture", **_CUBE_OUT),
)
_PREFILTER_GROUP = Group(
    "env_prefilter",
    Slot("src", "texture", view_dimension="cube", visibility=COMPUTE),
    Slot("src_sampler", "sampler", visibility=COMPUTE),
    Slot("dst", "storage-texture", **_CUBE_OUT),
    Slot("params", "uniform", "PrefilterParams", visibility=COMPUTE),
    Slot("samples", "uniform", f"array<vec4<f32>, {TABLE_ROWS}>", visibility=COMPUTE),  # prefilter.py's rows
)
ShaderLayout("env_equirect", _EQUIRECT_GROUP, includes=())
ShaderLayout("env_downsample", _DOWNSAMPLE_GROUP, includes=())
ShaderLayout("env_prefilter", _PREFILTER_GROUP, includes=())
_UNIFORM_STRIDE = 256  # min-uniform-buffer-offset-alignment everywhere
_ROWS_ALIGN = _UNIFORM_STRIDE // 16  # sample rows (vec4<f32>) per alignment step
_CACHED = object()  # EnvironmentMaps(equirect=_CACHED): the cubes come from from_levels


def _groups(n):
    return (n + 7) // 8


def _equirect_config(ss: int):
    return ComputePipelineConfig(shader="env_equirect_to_cube.wgsl", entry="equirect_to_cube",
                                 defines=defines_tuple({"SS": ss}), groups=(_EQUIRECT_GROUP.layout(),),
                                 label="env.equirect_to_cube")


def _downsample_config():
    return ComputePipelineConfig(shader="env_downsample.wgsl", entry="downsample",
                                 groups=(_DOWNSAMPLE_GROUP.layout(),), label="env.downsample")


def _prefilter_config():
    return ComputePipelineConfig(shader="env_prefilter.wgsl", entry="prefilter", groups=(_PREFILTER_GROUP.layout(),),
                                 label="env.prefilter")


class EnvironmentMaps:
    """GPU environment resources built from an equirect HDR (path or array).

    Attributes: ``cube`` (radiance x ``radiance_scale``, ``cube_size``, full mips), ``specular``
    (prefiltered, ``specular_mips`` levels, also x ``radiance_scale``), ``sh`` (9, 3) float32 E/pi
    coefficients of the unscaled radiance, ``sh_packed`` (9, 4) float32 with intensity applied (see
    sh.pack_sh; its w, the cubes' factor, is intensity / radiance_scale), ``intensity``, ``built``, ``nbytes``.
    """

    def __init__(self, device, equirect, cube_size: int = 256, intensity: float = 1.0,
                 specular_size: int | None = None, specular_mips: int = 6, prefilter_samples: int = 64,
                 label: str = "env"):
        if not isinstance(cube_size, (int, np.integer)) or cube_size < 4 or cube_size & (cube_size - 1):
            raise ConfigError(f"environment cube_size must be a power of two >= 4, got {cube_size!r}")
        spec = int(specular_size or min(cube_size, 256))
        if spec < 1 or spec & (spec - 1) or spec > cube_size:
            raise ConfigError(f"specular_size must be a power of two <= cube_size, got {specular_size!r}")
        if not 1 <= prefilter_samples <= MAX_SAMPLES or not math.isfinite(intensity) or intensity < 0:
            raise ConfigError(f"bad environment settings: samples={prefilter_samples} intensity={intensity}")
        self.device = device
        self.label = label
        self.sheen = None  # its Charlie-prefiltered cube, made by sheen_cube.py when a frame has a sheen material
        self.intensity = float(intensity)
        self.cube_size = int(cube_size)
        self.prefilter_samples = int(prefilter_samples)
        self.built = False
        self._scratch = []
        self.on_record = None  # called with the build's encoder once the build is recorded
        self.radiance_scale = 1.0  # what the cubes' texels are the radiance times (set below / from_levels)
        self.specular_size, self.requested_specular_mips = spec, specular_mips
        if equirect is _CACHED:  # from_levels fills in the rest
            self._make_cubes(cube_size, spec, specular_mips)
            return
        prepared = equirect if isinstance(equirect, Equirect) else prepare_equirect(
            equirect, max_width=self.max_width(device))
        img = prepared.image
        self.source_shape = prepared.source_shape
        self.sh = prepared.sh.astype(np.float32)

        h, w = img.shape[:2]
        # The cubes hold radiance x radiance_scale: an environment brighter than f16 (a real sun reaches
        # 1e5..1e9) is scaled down as a whole instead of clipped, so reflections keep the sun's energy;
        # the renderer divides it back out through Frame.env_intensity (and multiplies the SH by it).
        peak = float(img.max()) if img.size else 0.0
        self.radiance_scale = F16_SAFE_MAX / peak if peak > F16_SAFE_MAX else 1.0
        rgba = np.empty((h, w, 4), dtype=np.float16)
        rgba[..., :3] = np.minimum(img * np.float32(self.radiance_scale), F16_SAFE_MAX)
        rgba[..., 3] = 1.0
        self.equirect = Texture(device, w, h, "rgba16float", usage=SAMPLED | COPY_DST, mips=1,
                                label=f"{label}.equirect")
        self.equirect.upload(rgba)
        self._make_cubes(cube_size, spec, specular_mips)

    @classmethod
    def from_levels(cls, device, cube_levels, specular_levels, sh, source_shape, cube_size: int = 256,
                    intensity: float = 1.0, specular_size: int | None = None, specular_mips: int = 6,
                    prefilter_samples: int = 64, label: str = "env", radiance_scale: float = 1.0):
        """Built maps from the mip levels a build produced (``environment/disk.py``): nothing to build."""
        maps = cls(device, _CACHED, cube_size, intensity, specular_size, specular_mips, prefilter_samples, label)
        if len(cube_levels) != maps.cube.mips or len(specular_levels) != maps.specular.mips:
            maps.destroy()
            raise ConfigError(f"{label}: cached levels do not match the cube shapes")
        for mip, level in enumerate(cube_levels):
            maps.cube.upload_layers(level, mip)
        for mip, level in enumerate(specular_levels):
            maps.specular.upload_layers(level, mip)
        maps.sh = np.asarray(sh, np.float32).reshape(9, 3)
        maps.source_shape = tuple(int(x) for x in source_shape)
        maps.radiance_scale = float(radiance_scale)
        maps.equirect = None
        maps.built = True
        return maps

    def _make_cubes(self, cube_size, spec, specular_mips):
        label, device = self.label, self.device
        if not hasattr(self, "equirect"):
            self.equirect = None
        usage = STORAGE | SAMPLED | TARGET | COPY_SRC | COPY_DST
        self.cube = Texture(device, cube_size, cube_size, CUBE_FORMAT, usage=usage, mips=0, dimension="cube",
                            label=f"{label}.cube")
        self.specular = Texture(device, spec, spec, CUBE_FORMAT, usage=usage, mips=specular_mips, dimension="cube",
                                label=f"{label}.specular")
        self.specular_mips = self.specular.mips
        # One 256-byte slot per specular mip (row count, 1 / sum of weights, base level) and a 64 KiB uniform
        # window of GGX sample rows per mip (prefilter.py: made in float64 on the CPU), each window starting
        # on a 256-byte boundary.
        params = np.zeros((self.specular_mips, _UNIFORM_STRIDE // 4), dtype=np.float32)
        tables, self._table_offsets, first = [], [], 0
        for m, count in enumerate(mip_sample_counts(self.prefilter_samples, self.specular_mips)):
            dst = max(1, spec >> m)
            rows, inv_weight = (sample_table(m / max(self.specular_mips - 1, 1), count, cube_size, dst, self.cube.mips)
                                if count else (np.zeros((0, 4), np.float32), 0.0))
            params[m, :1].view(np.uint32)[0] = len(rows)
            params[m, 1:3] = (inv_weight, max(math.log2(cube_size / dst), 0.0))
            padded = -(-len(rows) // _ROWS_ALIGN) * _ROWS_ALIGN
            tables.append(np.concatenate([rows, np.zeros((padded - len(rows), 4), np.float32)]))
            self._table_offsets.append(first * 16)
            first += padded
        tables.append(np.zeros((TABLE_ROWS, 4), np.float32))  # the last window's 64 KiB lies inside the buffer
        self.params = Buffer.from_array(device, params, usage=UNIFORM, label=f"{label}.prefilter params")
        self.samples = Buffer.from_array(device, np.concatenate(tables), usage=UNIFORM,
                                         label=f"{label}.prefilter samples")

    @staticmethod
    def max_width(device) -> int:
        """Widest equirect kept on the GPU: EQUIRECT_MAX_WIDTH within the device's texture limit."""
        return min(EQUIRECT_MAX_WIDTH, int(device.limits.get("max-texture-dimension-2d", 8192)))

    # --- views and packed data --------------------------------------------------------------
    @property
    def cube_view(self):
        return self.cube.view("cube")

    @property
    def specular_view(self):
        return self.specular.view("cube")

    @property
    def sh_packed(self) -> np.ndarray:
        packed = pack_sh(self.sh, self.intensity)
        packed[0, 3] = self.intensity / self.radiance_scale  # what the cubes' texels are multiplied by
        return packed

    @property
    def nbytes(self) -> int:
        """GPU memory: the equirect source, both cubes with all mips, the parameter and sample-row buffers (and
        a sheen cube, sheen_cube.py, once made)."""
        eq = self.equirect.nbytes if self.equirect is not None else 0
        sheen = self.sheen.nbytes if self.sheen is not None else 0
        return eq + self.cube.nbytes + self.specular.nbytes + self.params.size + self.samples.size + sheen

    def irradiance(self, n) -> np.ndarray:
        """CPU evaluation of the diffuse term for normals n (..., 3): E(n)/pi * intensity."""
        from .sh import eval_sh

        return eval_sh(self.sh, n) * self.intensity

    # --- build ------------------------------------------------------------------------------
    def record_build(self, encoder):
        """Record the whole build into ``encoder``; ``built`` is set (the caller submits it)."""
        dev = self.device
        if self.equirect is None:
            raise ConfigError(f"{self.label}: cannot rebuild after release_source()")
        self._scratch = []
        ss = max(1, min(4, math.ceil(self.source_shape[1] / 4 / self.cube_size)))
        configs = (_equirect_config(ss), _downsample_config(), _prefilter_config())
        dev.pipelines.prefetch(configs)  # the three compiled at once, in parallel
        pipe = dev.pipelines.get(configs[0])
        bg = _EQUIRECT_GROUP.bind(dev, {
            "src": self.equirect.view("2d"),
            "src_sampler": dev.samplers.get("repeat", "clamp-to-edge", mip="nearest"),
            "dst": self.cube.view("2d-array", base_mip=0, mip_count=1),
            "dst_copy": self._scratch_cube(0).view("2d-array"),
        }, label=f"{self.label}: equirect_to_cube")
        cp = encoder.begin_compute_pass(label="env.equirect_to_cube")
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups(_groups(self.cube_size), _groups(self.cube_size), 6)
        cp.end()
        self._record_mips(encoder)
        self._record_prefilter(encoder)
        if self.on_record is not None:  # e.g. the disk cache copying the result out in the same encoder
            self.on_record(encoder)
            self.on_record = None
        # Keep the scratch cubes until the caller has submitted (destroying a texture a recorded
        # command buffer uses is a validation error); release_source() destroys them.
        self.built = True

    def build(self):
        """Build now: own encoder, one submit. Returns self."""
        commands = CommandList(self.device, f"{self.label}.build")
        self.record_build(commands.encoder)
        commands.submit()
        self._release_scratch()
        return self

    def release_source(self):
        """Free the uploaded equirect and the build's scratch cubes once the build was submitted
        (a rebuild then needs a new EnvironmentMaps)."""
        if self.equirect is not None:
            self.equirect.destroy()
            self.equirect = None
        self._release_scratch()

    def _release_scratch(self):
        for t in self._scratch:
            t.destroy()
        self._scratch = []

    def _scratch_cube(self, level):
        # Single-mip copies of each cube level, only ever read by the next downsample (see
        # env_downsample.wgsl: the GL backend cannot read one level of a texture and store another).
        size = max(1, self.cube_size >> level)
        tex = Texture(self.device, size, size, CUBE_FORMAT, usage=STORAGE | SAMPLED, mips=1, dimension="cube",
                      label=f"{self.label}.scratch{level}")
        self._scratch.append(tex)
        return tex

    def _record_mips(self, encoder):
        # 2x2 box mips by compute, recorded into the caller's encoder: a render pass per face would
        # bind 2d views of single cube faces, which wgpu's GL backend cannot do.
        dev = self.device
        pipe = dev.pipelines.get(_downsample_config())
        sampler = dev.samplers.linear_clamp
        for level in range(1, self.cube.mips):
            src = self._scratch[level - 1]
            bg = _DOWNSAMPLE_GROUP.bind(dev, {
                "src": src.view("cube"),
                "src_sampler": sampler,
                "dst": self.cube.view("2d-array", base_mip=level, mip_count=1),
                "dst_copy": self._scratch_cube(level).view("2d-array"),
            }, label=f"{self.label}: downsample {level}")
            size = max(1, self.cube_size >> level)
            # One pass per level: WebGPU orders passes, and level N reads what level N-1 wrote.
            cp = encoder.begin_compute_pass(label="env.cube mips")
            cp.set_pipeline(pipe)
            cp.set_bind_group(0, bg)
            cp.dispatch_workgroups(_groups(size), _groups(size), 6)
            cp.end()

    def _record_prefilter(self, encoder):
        dev = self.device
        pipe = dev.pipelines.get(_prefilter_config())
        sampler = dev.samplers.get("clamp-to-edge", "clamp-to-edge", mip="nearest")  # whole levels (prefilter.py)
        first = 0
        # Roughness 0 at full size is the radiance's mip 0 as it is: a copy (a fifth of the prefilter's time on
        # lavapipe), except on wgpu's GL backend, where a copy between cube textures leaves zeros (measured:
        # tests/render/test_ibl_energy.py), so the shader's count-0 path copies it there.
        if self.specular.width == self.cube_size and "gl" not in str(dev.backend).lower():
            encoder.copy_texture_to_texture({"texture": self.cube.wgpu, "mip_level": 0, "origin": (0, 0, 0)},
                                            {"texture": self.specular.wgpu, "mip_level": 0, "origin": (0, 0, 0)},
                                            (self.cube_size, self.cube_size, 6))
            first = 1
        cp = encoder.begin_compute_pass(label="env.prefilter")
        cp.set_pipeline(pipe)
        for m in range(first, self.specular_mips):
            bg = _PREFILTER_GROUP.bind(dev, {
                "src": self.cube_view,
                "src_sampler": sampler,
                "dst": self.specular.view("2d-array", base_mip=m, mip_count=1),
                "params": self.params.binding(m * _UNIFORM_STRIDE, 16),
                "samples": self.samples.binding(self._table_offsets[m], TABLE_ROWS * 16),
            }, label=f"{self.label}: prefilter {m}")
            size = max(1, self.specular.width >> m)
            cp.set_bind_group(0, bg)
            cp.dispatch_workgroups(_groups(size), _groups(size), 6)
        cp.end()

    def destroy(self):
        self.release_source()
        if self.sheen is not None:  # the sheen cube made from this one (sheen_cube.py)
            self.sheen.destroy()
            self.sheen = None
        for t in (self.cube, self.specular):
            t.destroy()
        self.params.destroy()
        self.samples.destroy()
        self.built = False

    def __repr__(self):
        return (f"<EnvironmentMaps {self.label!r} cube={self.cube_size} "
                f"specular={self.specular.width}x{self.specular_mips} "
                f"{self.nbytes / 2**20:.1f} MiB built={self.built}>")
