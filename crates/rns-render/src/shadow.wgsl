// Shadow pass: depth of the instanced meshes seen from the light (orthographic).
// Prefixed with common.wgsl (the uniforms `g`, the instanced vertex `MeshIn`).

@vertex
fn vs_shadow(in: MeshIn) -> @builtin(position) vec4<f32> {
    let model = mat4x4<f32>(in.m0, in.m1, in.m2, in.m3);
    return g.light_view_proj * (model * vec4<f32>(in.pos, 1.0));
}

// A triangle over the whole map at the far plane (depth 1, the clear value): drawn with the
// depth test "always" inside a scissor rectangle, it clears that rectangle only.
@vertex
fn vs_clear(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 1.0, 1.0);
}
