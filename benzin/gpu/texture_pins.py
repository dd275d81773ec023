"""Pinned texture call sites: ``sample_texture_pin<k>``, a pool sample whose pool is fixed when the
pipeline is made (WGSL generated into the descriptor tables' include).

``sample_texture_grad(id, ...)`` switches over every pool the table may point at. A GPU takes one case (the
value is uniform per draw); a CPU rasterizer (llvmpipe) runs every case's texture sample for every pixel,
so DamagedHelmet's five material samples cost ten texture filters with its two pools. A call site whose
textures all live in one pool can be compiled against that pool alone: define ``TEXTURE_PIN<k>`` = pool slot
+ 1 (0 or undefined: the switch, as before). Same texels, same filter, same image; only the cases that
cannot be taken are left out. The renderer pins where measured faster (render/lighting_mode.py).

With ``IMPLICIT_LOD`` a pinned site samples with implicit derivatives: llvmpipe then selects the mip once per 2x2
quad instead of from four given gradients for every pixel (the orbit job's frame ~10 % cheaper, docs/benchmarks.md,
eighth round); an unpinned one is the gradient switch as above.
"""

from __future__ import annotations

PIN_SITES = 5  # call sites: the glTF core material slots (base colour, metal-rough, normal, occlusion, emissive)


def pin_defines(pools) -> dict:
    """``TEXTURE_PIN<k>`` defines for the call sites whose pool is known (``pools[k]``: a slot or None)."""
    return {f"TEXTURE_PIN{k}": str(p + 1) for k, p in enumerate(pools) if p is not None}


def pinned_wgsl(max_pools: int, preprocessor: bool = True, sites: int = PIN_SITES) -> list:
    """Lines of WGSL defining ``sample_texture_pin0 .. pin<sites-1>`` (without ``preprocessor``: plain WGSL,
    every site the switch). Each takes the texture's table entry ``e`` = (pool slot, layer) and its gradients."""
    out = []
    for k in range(sites):
        name = f"TEXTURE_PIN{k}"
        head = (f"fn sample_texture_pin{k}(e: vec2<u32>, uv: vec2<f32>, ddx: vec2<f32>, ddy: vec2<f32>)"
                " -> vec4<f32> {")
        if not preprocessor:
            out += [head, "    return sample_texture_grad_entry(e, uv, ddx, ddy);", "}"]
            continue
        out += [f"#ifndef {name}", f"#define {name} 0", "#endif", head]
        for i in range(max_pools):
            # IMPLICIT_LOD: the derivatives the rasterizer takes itself (textureSample). Only where the caller's
            # control flow is uniform (a fragment stage whose slot entries are uniform values) and the coordinates
            # are the texture's own (no sampler-state emulation, which needs the given gradients).
            out += [f"#{'if' if i == 0 else 'elif'} {name} == {i + 1}", "#ifdef IMPLICIT_LOD",
                    f"    return textureSample(bz_pool_{i}, bz_linear, uv, i32(e.y));", "#else",
                    f"    return textureSampleGrad(bz_pool_{i}, bz_linear, uv, i32(e.y), ddx, ddy);", "#endif"]
        out += ["#else", "    return sample_texture_grad_entry(e, uv, ddx, ddy);", "#endif", "}"]
    return out
