// The uniforms every pass reads, prefixed to scene.wgsl and shadow.wgsl (gpu.rs). The Rust
// side is `Globals` in gpu.rs; a test checks that the two layouts are the same.

struct Globals {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit vector towards the light; w: 1 if shadows are on.
    light_dir: vec4<f32>,
    // x: floor height, y: checker tile (m), z: shadow-map texel (uv), w: shadow-map texel (m).
    floor: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

