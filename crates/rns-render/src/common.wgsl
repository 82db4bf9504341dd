// What every pass shares, prefixed to scene.wgsl and shadow.wgsl (gpu.rs): the uniforms (the Rust
// side is `Globals` in gpu.rs; a test checks that the two layouts are the same) and the vertex of
// the instanced meshes (the Rust side is the vertex and instance layouts in gpu.rs).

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

// One vertex of an instanced mesh: position and normal, then the instance's model matrix
// (columns) and colour.
struct MeshIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
};
