/*
contributors: gabor-viewer authors
description: |
    Blender's Gabor Texture node (blender_gabor.glsl, docs/spec.md §11) in WGSL: its lookup3
    hash of the cell's and the impulse's float bits, the 3^dim cells of 8 impulses each, and
    the node's outputs, function by function as the GLSL. No overloading in WGSL: the 2-D and
    3-D node are blenderGabor2 and blenderGabor3.
use:
    - fn blenderGabor2(vector: vec3<f32>, scale: f32, frequency: f32, anisotropy: f32,
          orientation: f32) -> vec3<f32>
    - fn blenderGabor3(vector: vec3<f32>, scale: f32, frequency: f32, anisotropy: f32,
          direction: vec3<f32>) -> vec3<f32>
          the node's (Value, Phase, Intensity) at Vector
    - fn blenderGaborNoise(dim: i32, p: vec3<f32>, frequency: f32, isotropy: f32,
          orientation: vec3<f32>) -> vec2<f32>   the complex sum
options:
    - BLENDER_GABOR_IMPULSES: impulses per cell, a `const` below (8, the node's)
examples:
    - let node = blenderGabor2(vec3<f32>(uv, 0.0), 5.0, 2.0, 1.0, 0.785398);
license: MIT
*/

const BLENDER_GABOR_IMPULSES: i32 = 8;
const BLENDER_GABOR_PI: f32 = 3.14159265358979;
const BLENDER_GABOR_INIT: u32 = 0xDEADBEEFu;
const BLENDER_GABOR_SIGMA2: f32 = 1.0;        // sqrt(8 * 1/2 * 1/4)
const BLENDER_GABOR_SIGMA3: f32 = 0.8408964;  // sqrt(8 * 1/2 / (4 sqrt 2))

fn blenderRot(x: u32, k: u32) -> u32 { return (x << k) | (x >> (32u - k)); }

fn blenderMix(v: vec3<u32>) -> vec3<u32> {
    var a = v.x; var b = v.y; var c = v.z;
    a -= c; a ^= blenderRot(c, 4u); c += b;
    b -= a; b ^= blenderRot(a, 6u); a += c;
    c -= b; c ^= blenderRot(b, 8u); b += a;
    a -= c; a ^= blenderRot(c, 16u); c += b;
    b -= a; b ^= blenderRot(a, 19u); a += c;
    c -= b; c ^= blenderRot(b, 4u); b += a;
    return vec3<u32>(a, b, c);
}

fn blenderFinal(v: vec3<u32>) -> u32 {
    var a = v.x; var b = v.y; var c = v.z;
    c = (c ^ b) - blenderRot(b, 14u);
    a = (a ^ c) - blenderRot(c, 11u);
    b = (b ^ a) - blenderRot(a, 25u);
    c = (c ^ b) - blenderRot(b, 16u);
    a = (a ^ c) - blenderRot(c, 4u);
    b = (b ^ a) - blenderRot(a, 14u);
    c = (c ^ b) - blenderRot(b, 24u);
    return c;
}

// lookup3 of three / four 32-bit keys (the float bits of cell and impulse index)
fn blenderHash3(k: vec3<u32>) -> u32 {
    return blenderFinal(vec3<u32>(BLENDER_GABOR_INIT + 25u) + k);
}

fn blenderHash4(k: vec4<u32>) -> u32 {
    let v = blenderMix(vec3<u32>(BLENDER_GABOR_INIT + 29u) + k.xyz);
    return blenderFinal(vec3<u32>(v.x + k.w, v.y, v.z));
}

// a hash as a float in [0, 1]: f32(h) * 2^-32 (1.0 can occur)
fn blenderUnit(h: u32) -> f32 { return f32(h) * 2.3283064365386963e-10; }
fn blenderUnit3(k: vec3<f32>) -> f32 { return blenderUnit(blenderHash3(bitcast<vec3<u32>>(k))); }
fn blenderUnit4(k: vec4<f32>) -> f32 { return blenderUnit(blenderHash4(bitcast<vec4<u32>>(k))); }

// one impulse's term, d2 = |d|^2 and projection = d.omega for the offset d from it:
// +-(1/2 + 1/2 cos(pi d2)) exp(-pi d2) e^(2 pi i F projection) inside d2 < 1 (- where
// weightU < 1/2), 0 outside: (real, imaginary)
fn blenderImpulse(d2: f32, projection: f32, weightU: f32, frequency: f32) -> vec2<f32> {
    let phase = 2.0 * BLENDER_GABOR_PI * frequency * projection;
    let envelope = (0.5 + 0.5 * cos(BLENDER_GABOR_PI * d2)) * exp(-BLENDER_GABOR_PI * d2);
    let inside = select(0.0, select(1.0, -1.0, weightU < 0.5), d2 < 1.0);
    return inside * envelope * vec2<f32>(cos(phase), sin(phase));
}

// the 3-D kernel's orientation: the direction, or its spherical angles jittered by
// u * pi * isotropy (as atan: the same angles as acos, without its coarse approximations)
fn blenderOrientation3(direction: vec3<f32>, isotropy: f32, c: vec3<f32>,
                       seed: f32) -> vec3<f32> {
    if (isotropy == 0.0) { return direction; }
    var inclination = atan2(length(direction.xy), direction.z);
    var azimuth = atan2(direction.y, direction.x);
    inclination += blenderUnit4(vec4<f32>(c, seed)) * BLENDER_GABOR_PI * isotropy;
    azimuth += blenderUnit4(vec4<f32>(c.z, c.x, seed, c.y)) * BLENDER_GABOR_PI * isotropy;
    return vec3<f32>(sin(inclination) * cos(azimuth), sin(inclination) * sin(azimuth),
                     cos(inclination));
}

// impulse `seed` / 3 of cell c at `here` = point - cell corner: its orientation, centre and
// weight from the hashes of the dimension's node (2-D: hash3 of c.xy, the orientation in
// orientation.x; 3-D: hash4 of c, orientation the direction)
fn blenderTerm(dim: i32, here: vec3<f32>, c: vec3<f32>, seed: f32, frequency: f32,
               isotropy: f32, orientation: vec3<f32>) -> vec2<f32> {
    let s1 = seed + 1.0;
    if (dim == 2) {
        let omega = orientation.x
                  + (blenderUnit3(vec3<f32>(c.xy, seed)) - 0.5) * BLENDER_GABOR_PI * isotropy;
        let centre = vec2<f32>(blenderUnit3(vec3<f32>(c.xy, s1)),
                               blenderUnit3(vec3<f32>(s1, c.xy)));
        let d = here.xy - centre;
        return blenderImpulse(dot(d, d), dot(d, vec2<f32>(cos(omega), sin(omega))),
                              blenderUnit3(vec3<f32>(c.xy, seed + 2.0)), frequency);
    }
    let omega = blenderOrientation3(orientation, isotropy, c, seed);
    let centre = vec3<f32>(blenderUnit4(vec4<f32>(c, s1)),
                           blenderUnit4(vec4<f32>(c.z, c.x, s1, c.y)),
                           blenderUnit4(vec4<f32>(s1, c.z, c.y, c.x)));
    let d = here - centre;
    return blenderImpulse(dot(d, d), dot(d, omega), blenderUnit4(vec4<f32>(c, seed + 2.0)),
                          frequency);
}

// the complex sum over the 3^dim cells around p (dim 2: p.z = 0), BLENDER_GABOR_IMPULSES each
fn blenderGaborNoise(dim: i32, p: vec3<f32>, frequency0: f32, isotropy: f32,
                     orientation: vec3<f32>) -> vec2<f32> {
    let base = floor(p);
    let local = p - base;
    let frequency = max(0.001, frequency0);
    let layers = select(0, 1, dim == 3);
    var sum = vec2<f32>(0.0);
    for (var dk = -layers; dk <= layers; dk++) {
        for (var dj = -1; dj <= 1; dj++) {
            for (var di = -1; di <= 1; di++) {
                let offset = vec3<f32>(f32(di), f32(dj), f32(dk));
                let c = base + offset;
                let here = local - offset;
                for (var k = 0; k < BLENDER_GABOR_IMPULSES; k++) {
                    sum += blenderTerm(dim, here, c, f32(3 * k), frequency, isotropy,
                                       orientation);
                }
            }
        }
    }
    return sum;
}

// the node's outputs of the complex sum s: (Value, Phase, Intensity)
fn blenderOutputs(s: vec2<f32>, sigma: f32) -> vec3<f32> {
    let scale = 6.0 * sigma;
    return vec3<f32>(0.5 + 0.5 * s.y / scale,
                     (atan2(s.y, s.x) + BLENDER_GABOR_PI) / (2.0 * BLENDER_GABOR_PI),
                     length(s) / scale);
}

fn blenderGabor2(vector: vec3<f32>, scale: f32, frequency: f32, anisotropy: f32,
                 orientation: f32) -> vec3<f32> {
    let s = blenderGaborNoise(2, vec3<f32>(vector.xy * scale, 0.0), frequency,
                              1.0 - clamp(anisotropy, 0.0, 1.0), vec3<f32>(orientation, 0.0, 0.0));
    return blenderOutputs(s, BLENDER_GABOR_SIGMA2);
}

fn blenderGabor3(vector: vec3<f32>, scale: f32, frequency: f32, anisotropy: f32,
                 direction: vec3<f32>) -> vec3<f32> {
    let s = blenderGaborNoise(3, vector * scale, frequency, 1.0 - clamp(anisotropy, 0.0, 1.0),
                              normalize(direction));
    return blenderOutputs(s, BLENDER_GABOR_SIGMA3);
}
