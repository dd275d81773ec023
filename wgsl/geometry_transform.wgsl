// The one vertex transform of the visibility-buffer paths (the hardware vis pass and the compute
// rasterizer call it, so both put a vertex at bit-identical clip coordinates): model -> world -> clip
// through the draw record and the bound View. Camera-relative rendering changes only this file.
fn world_position(d: Draw, p: vec3<f32>) -> vec4<f32> {
    return d.world_from_model * vec4<f32>(p, 1.0);
}

fn clip_position(d: Draw, p: vec3<f32>) -> vec4<f32> {
    return view.clip_from_world * world_position(d, p);
}
