// Main pass: sky, floor and instanced meshes. Colours are linear; the target is sRGB.
// Prefixed with common.wgsl (the uniforms `g`, the instanced vertex `MeshIn`).

@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

const SUN: vec3<f32> = vec3<f32>(1.0, 0.96, 0.9);
const SKY_AMBIENT: vec3<f32> = vec3<f32>(0.42, 0.47, 0.56);
const GROUND_AMBIENT: vec3<f32> = vec3<f32>(0.20, 0.19, 0.18);
const SKY_TOP: vec3<f32> = vec3<f32>(0.20, 0.34, 0.58);
const SKY_HORIZON: vec3<f32> = vec3<f32>(0.72, 0.78, 0.85);
// Floor fades into the horizon colour between these distances from the eye (m).
const FOG_START: f32 = 2.5;
const FOG_END: f32 = 12.0;

fn sky(dir: vec3<f32>) -> vec3<f32> {
    let t = clamp(dir.z, 0.0, 1.0);
    // Below the horizon (seen only past the floor's edge) keep the horizon colour.
    return mix(SKY_HORIZON, SKY_TOP, pow(t, 0.6));
}

// Fraction of light reaching `p` (1 = lit): PCF with hardware comparison.
fn shadow_factor(p: vec3<f32>, n: vec3<f32>) -> f32 {
    if (g.light_dir.w < 0.5) {
        return 1.0;
    }
    let texel = g.floor.z;
    // Normal offset (scaled by the texel footprint) against acne on surfaces grazing the light.
    let ndl = dot(n, g.light_dir.xyz);
    let offset = n * (1.5 + 2.0 * (1.0 - clamp(ndl, 0.0, 1.0))) * g.floor.w;
    let lp = g.light_view_proj * vec4<f32>(p + offset, 1.0);
    let ndc = lp.xyz / lp.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return 1.0;
    }
    // A receiver beyond the far plane (floor far below the casters) is still shadowed by
    // anything stored in the map: compare at depth 1, the value of an empty texel.
    let depth = min(ndc.z, 1.0);
    // Four bilinear comparison taps at ±0.75 texel: a smooth ~3×3-texel penumbra for the
    // price of four samples (texture fetches dominate on software rasterisers).
    let o = 0.75 * texel;
    var sum = textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-o, -o), depth);
    sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(o, -o), depth);
    sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-o, o), depth);
    sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(o, o), depth);
    return 0.25 * sum;
}

// `shadowed`: false for annotations, which stay as bright in the robot's shadow as in the sun.
fn shade(base: vec3<f32>, n_in: vec3<f32>, p: vec3<f32>, spec_strength: f32, shadowed: bool) -> vec3<f32> {
    let v = normalize(g.eye.xyz - p);
    // Two-sided: a face seen from behind (open meshes, inside of a cap) is lit as its front.
    var n = normalize(n_in);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let l = g.light_dir.xyz;
    let ndl = max(dot(n, l), 0.0);
    var lit = 1.0;
    if (shadowed) {
        lit = shadow_factor(p, n);
    }
    let hemi = mix(GROUND_AMBIENT, SKY_AMBIENT, n.z * 0.5 + 0.5);
    let h = normalize(l + v);
    let spec = spec_strength * pow(max(dot(n, h), 0.0), 40.0) * step(0.0, ndl) * lit;
    return base * (hemi * 0.55 + SUN * ndl * lit * 0.85) + SUN * spec;
}

// ---------------------------------------------------------------- sky (fullscreen triangle)

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    // World direction of the eye ray; interpolating it linearly is exact for a ray direction.
    @location(0) dir: vec3<f32>,
};

// Drawn last at the far plane with a LessEqual depth test: only pixels nothing else covered
// run this shader.
@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    let far = g.inv_view_proj * vec4<f32>(x, y, 1.0, 1.0);
    var out: SkyOut;
    out.clip = vec4<f32>(x, y, 1.0, 1.0);
    out.dir = far.xyz / far.w - g.eye.xyz;
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    return vec4<f32>(sky(normalize(in.dir)), 1.0);
}

// ---------------------------------------------------------------- depth open (incremental frames)

// A triangle over the whole target at the far plane: drawn with the depth test "always" and
// no colour writes inside a scissor rectangle, it resets the depth there to the clear value.
@vertex
fn vs_depth_open(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 1.0, 1.0);
}

@fragment
fn fs_depth_open() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}

// ---------------------------------------------------------------- floor (one big quad)

struct FloorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_floor(@builtin(vertex_index) i: u32) -> FloorOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    // Centred under the eye so the floor reaches the fog distance in every direction.
    let c = corners[i] * 40.0 + g.eye.xy;
    let world = vec3<f32>(c, g.floor.x);
    var out: FloorOut;
    out.clip = g.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

// Box-filtered checker (integral of the checker over the pixel footprint `w`, in tiles): no
// moiré far away.
fn checker(p: vec2<f32>, w: vec2<f32>) -> f32 {
    let i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
    return 0.5 - 0.5 * i.x * i.y;
}

@fragment
fn fs_floor(in: FloorOut) -> @location(0) vec4<f32> {
    // One derivative for both patterns: the footprint of the 1 m lines is the tile footprint
    // times the tile size.
    let q = in.world.xy;
    let wq = max(fwidth(q), vec2<f32>(1e-4 * g.floor.y));
    let c = checker(q / g.floor.y, wq / g.floor.y);
    // 1 m lines, a bit darker, also filtered.
    let d = abs(fract(q + 0.5) - 0.5) / wq;
    let line = 1.0 - clamp(min(d.x, d.y) - 0.5, 0.0, 1.0);
    let base = mix(vec3<f32>(0.55, 0.55, 0.53), vec3<f32>(0.63, 0.63, 0.61), c) * (1.0 - 0.25 * line);
    // `shade` with the floor's constant normal folded in (the eye may be below the floor: the
    // plane is lit two-sided like every surface).
    let to_eye = g.eye.xyz - in.world;
    let dist = length(to_eye);
    let v = to_eye / dist;
    let up = select(-1.0, 1.0, v.z >= 0.0);
    let n = vec3<f32>(0.0, 0.0, up);
    let l = g.light_dir.xyz;
    let ndl = max(l.z * up, 0.0);
    let lit = shadow_factor(in.world, n);
    let hemi = mix(GROUND_AMBIENT, SKY_AMBIENT, up * 0.5 + 0.5);
    let h = normalize(l + v);
    let spec = 0.05 * pow(max(h.z * up, 0.0), 40.0) * lit;
    var col = base * (hemi * 0.55 + SUN * ndl * lit * 0.85) + SUN * spec;
    col = mix(col, sky(-v), smoothstep(FOG_START, FOG_END, dist));
    return vec4<f32>(col, 1.0);
}

// ---------------------------------------------------------------- instanced meshes (`MeshIn`: common.wgsl)

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // rgb: linear colour; a: 1 for solids, 0 for annotations (not shadowed).
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_mesh(in: MeshIn) -> MeshOut {
    let model = mat4x4<f32>(in.m0, in.m1, in.m2, in.m3);
    let world = model * vec4<f32>(in.pos, 1.0);
    // Inverse transpose of the 3×3 part up to a positive factor (cofactor matrix): correct
    // normals under the non-uniform scale of boxes and cylinders.
    let c0 = in.m0.xyz;
    let c1 = in.m1.xyz;
    let c2 = in.m2.xyz;
    let n = cross(c1, c2) * in.normal.x + cross(c2, c0) * in.normal.y + cross(c0, c1) * in.normal.z;
    var out: MeshOut;
    out.clip = g.view_proj * world;
    out.world = world.xyz;
    out.normal = n;
    out.color = in.color;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(in.color.rgb, in.normal, in.world, 0.25, in.color.a > 0.5), 1.0);
}

// Annotations where a solid hides them: drawn over it (depth test "greater", no depth write),
// blended at this opacity (`ANNOTATION_XRAY_OPACITY` in scene.rs).
const XRAY_OPACITY: f32 = 0.55;

@fragment
fn fs_xray(in: MeshOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(in.color.rgb, in.normal, in.world, 0.25, false), XRAY_OPACITY);
}
