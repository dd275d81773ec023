// Geometry pass -> G-buffer (layout documented in benzin/render/passes/gbuffer.py).
// Pass-level defines: NORMAL_OCT (octahedral normal target; NORMAL_UNORM: stored *0.5+0.5 in rg8unorm),
// EMISSIVE_TARGET (the scene has emission), IDS_TARGET (draw ids). Material defines: see
// geometry_material.wgsl.
#include "gen_layout_geometry.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_material.wgsl"
#include "gbuffer_write.wgsl"

@fragment
fn fs_main(in: VsOut, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(evaluate_material(in, front), in.draw);
}
