// The compute path's resolve input (vis_resolve.wgsl with VIS_BUFFER): a pixel's cell of the compute
// rasterizer (element, depth bits; 0 = empty) -> (draw + 1, triangle), and its depth written for the
// lighting. With HW_MERGE the hardware pass of the alpha-masked batches left ids + depth of its own:
// the nearer surface (reversed-Z: the larger depth) wins. With IDS_OUT draw + 1 is kept in an r32uint texture
// too (the instance/semantic outputs read it; the point/line pass adds its own).
#include "vis_elements.wgsl"

fn cell_ids(p: vec2<i32>) -> vec2<u32> {
    let cell = vis_cells[u32(p.y) * u32(view.viewport.x) + u32(p.x)];
    var depth = bitcast<f32>(cell.y);
    var ids = vec2<u32>(0u);
    if (cell.y != 0u) {
        ids = element_ids(cell.x);
    }
#ifdef HW_MERGE
    let hw = textureLoad(hw_depth, p, 0).x;
    if (hw > depth) {
        depth = hw;
        ids = textureLoad(hw_vis, p, 0).xy;
    }
#endif
    textureStore(out_depth, p, vec4<f32>(depth, 0.0, 0.0, 0.0));
#ifdef IDS_OUT
    textureStore(out_vis, p, vec4<u32>(ids.x, 0u, 0u, 0u));
#endif
    return ids;
}
