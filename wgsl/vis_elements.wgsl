// Elements of the compute rasterizer: every (instance, triangle) of its batches numbered in one
// range, batch after batch, instance after instance (benzin/render/raster/batches.py builds the
// table). The rasterizer runs one thread per element; the resolve turns the element a pixel holds
// back into the (draw + 1, triangle) pair the hardware visibility pass writes.

// The batch holding ``element``: the last whose element_offset is <= element.
fn find_batch(element: u32) -> u32 {
    var lo = 0u;
    var hi = arrayLength(&raster_batches) - 1u;
    while (lo < hi) {
        let mid = (lo + hi + 1u) / 2u;
        if (raster_batches[mid].element_offset <= element) {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    return lo;
}

// (draw + 1, triangle in the index pool) of an element, as vis.wgsl numbers them.
fn element_ids(element: u32) -> vec2<u32> {
    let b = raster_batches[find_batch(element)];
    let local = element - b.element_offset;
    let instance = local / b.triangle_count;
    return vec2<u32>(b.first_draw + instance + 1u, b.first_triangle + local - instance * b.triangle_count);
}
