// The G-buffer as the passes after the geometry read it (group 1; passes/lighting.py gbuffer_group()).
// Everything is read with textureLoad, so any float format works (sRGB targets decode on load).
@group(1) @binding(0) var gb_albedo: texture_2d<f32>;
@group(1) @binding(1) var gb_normal: texture_2d<f32>;
@group(1) @binding(2) var gb_material: texture_2d<f32>;
@group(1) @binding(3) var gb_depth: texture_2d<f32>;  // depth32float as unfilterable float: GLSL (GL backend) cannot textureLoad a depth texture
#ifdef EMISSIVE_TARGET
@group(1) @binding(4) var gb_emissive: texture_2d<f32>;
#endif
