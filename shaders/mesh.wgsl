// Instanced, lit triangle meshes: bones, joint markers, muscle tubes, arrows.
//
// Lighting: a hemisphere ambient (sky above, ground below) plus a key and a
// fill light that stay fixed relative to the camera, so every view is lit
// from the upper left; a soft Blinn-Phong highlight; and a rim light on
// highlighted instances. Colours arrive linear; the target encodes sRGB
// unless `globals.params.z` asks the shader to do it.

struct Globals {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // Direction towards the light (world), w = intensity.
    key_light: vec4<f32>,
    fill_light: vec4<f32>,
    sky_color: vec4<f32>,
    ground_color: vec4<f32>,
    bg_top: vec4<f32>,
    bg_bottom: vec4<f32>,
    // x: 1 = unlit (flat colours), y: specular strength,
    // z: 1 = encode sRGB in the shader, w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec4<f32>,
    @location(7) normal_1: vec4<f32>,
    @location(8) normal_2: vec4<f32>,
    @location(9) color: vec4<f32>,
    // x: highlight strength 0..1.
    @location(10) params: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) highlight: f32,
};

@vertex
fn vs_main(v: VertexIn, inst: InstanceIn) -> VertexOut {
    let model = mat4x4<f32>(inst.model_0, inst.model_1, inst.model_2, inst.model_3);
    let normal_matrix = mat3x3<f32>(inst.normal_0.xyz, inst.normal_1.xyz, inst.normal_2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = normal_matrix * v.normal;
    out.color = inst.color;
    out.highlight = inst.params.x;
    return out;
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

fn finish(c: vec3<f32>, a: f32) -> vec4<f32> {
    if (globals.params.z > 0.5) {
        return vec4<f32>(linear_to_srgb(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0))), a);
    }
    return vec4<f32>(c, a);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return shade(in, front);
}

/// Opacity of muscle parts hidden behind bones (the second muscle pass).
const GHOST_ALPHA: f32 = 0.45;

/// Muscle parts behind bones: the same shading, faint.
@fragment
fn fs_ghost(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let c = shade(in, front);
    return vec4<f32>(c.rgb, c.a * GHOST_ALPHA);
}

fn shade(in: VertexOut, front: bool) -> vec4<f32> {
    if (globals.params.x > 0.5) {
        return finish(in.color.rgb, in.color.a);
    }
    var n = normalize(in.normal);
    // Thin plates and mirrored instances show their back faces: light them
    // as seen.
    if (!front) {
        n = -n;
    }
    let v = normalize(globals.camera_pos.xyz - in.world_pos);
    let key = normalize(globals.key_light.xyz);
    let fill = normalize(globals.fill_light.xyz);
    let hemi = mix(globals.ground_color.rgb, globals.sky_color.rgb, 0.5 + 0.5 * n.y);
    let diffuse = globals.key_light.w * max(dot(n, key), 0.0)
        + globals.fill_light.w * max(dot(n, fill), 0.0);
    let h = normalize(key + v);
    let spec = globals.params.y * pow(max(dot(n, h), 0.0), 40.0) * globals.key_light.w;
    let rim = in.highlight * pow(1.0 - max(dot(n, v), 0.0), 1.5);
    let base = in.color.rgb * (1.0 + 0.35 * in.highlight);
    let lit = base * (hemi + diffuse) + vec3<f32>(spec);
    let c = mix(lit, vec3<f32>(1.0, 0.97, 0.8), clamp(rim, 0.0, 1.0));
    return finish(c, in.color.a);
}
