#include "shaders.h"

namespace synmov::gl {

const char* const kVertexShader = R"glsl(#version 450 core
layout(location = 0) in vec4 a_clip;
layout(location = 1) in vec3 a_world;
layout(location = 2) in vec3 a_normal;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in vec2 a_lightmap;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec2 v_lightmap;
void main() {
  gl_Position = a_clip;
  v_world = a_world;
  v_normal = a_normal;
  v_uv = a_uv;
  v_lightmap = a_lightmap;
}
)glsl";

// The fragment shader is compiled twice: with SYNMOV_SHADE 1 (all channels) and 0 (depth and ids
// only: no shading work when RGB is not requested; coverage and depth are unaffected because
// the shader never writes gl_FragDepth and never discards).
//
// `precise` keeps NIR from fusing a*b+c into an FMA that the C++ side (built with
// -ffp-contract=off) does not do, so the two shaders round the same where the inputs agree.
// Tables and lights are uniform blocks: llvmpipe reads them as constant buffers, much faster
// than per-lane SSBO loads.
const char* const kFragmentShader = R"glsl(
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec2 v_lightmap;  // chart coordinates, texels (DrawVertex::lightmap)
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out float o_depth;
layout(location = 2) out uvec2 o_ids;

uniform uvec2 u_ids;  // (instance id, object id) of the batch

#if SYNMOV_SHADE
// enc[k] (k = 1..255) is the smallest float linear value that synmov::linear_to_srgb8 maps to
// k or more (enc[0] = -inf); dec[i] is the linear value of sRGB byte i, as the software path
// decodes it; bucket bytes: see encode_srgb8. Floats are packed four to a vec4 and bytes four to
// a uint (std140 would pad array elements to 16 bytes).
layout(std140, binding = 0) uniform Tables {
  vec4 enc4[64];
  vec4 dec4[64];
  uvec4 bucket4[SYNMOV_SRGB_BUCKETS / 16];
};
// Per light: position.xyz and inv_radius2 (.w), intensity.rgb, attenuation (constant, linear,
// quadratic); the other .w unused.
layout(std140, binding = 1) uniform Lights {
  vec4 light_data[3 * SYNMOV_MAX_LIGHTS];
};

uniform uint u_light_count;
// Shadow mask of the frame (bit l: light l blocked), R16UI in GL window rows; read only when
// u_shadowed != 0.
uniform int u_shadowed;
uniform usampler2D u_shadow_mask;
uniform vec3 u_ambient;
uniform vec3 u_albedo;
uniform int u_has_texture;
uniform usampler2D u_texture;  // RGB8UI: raw sRGB bytes, decoded through dec
// Shading by-products (docs/shading.md): lost (bits 0-15) | darkened << 16, where the shadow
// mask is non-zero, else 0. The draw buffer is enabled only when the frame has shadows.
layout(location = 4) out uint o_shadow;

// Baked light of the batch (docs/shading.md "Colour"). u_chart >= 0: the chart's first texel in
// the chart buffers (texel (i, j) at u_chart + j * W + i, (W, H) = u_chart_size); -1: the batch
// uses u_light_factor and u_indirect. Bit l of u_light_mask clear: light l (< 16) has V = 0 on
// the whole batch and is skipped (adding its zero term would leave the sums unchanged).
uniform int u_chart;
uniform ivec2 u_chart_size;
uniform float u_light_factor[SYNMOV_MAX_BAKED_LIGHTS];
uniform vec3 u_indirect;
uniform uint u_light_mask;
uniform usamplerBuffer u_chart_visible;  // R16UI: LightmapChart::visible
uniform samplerBuffer u_chart_indirect;  // RGB32F: LightmapChart::indirect

float enc(uint k) { return enc4[k >> 2u][k & 3u]; }
float dec(uint i) { return dec4[i >> 2u][i & 3u]; }

uint bucket(uint b) { return (bucket4[b >> 4u][(b >> 2u) & 3u] >> (8u * (b & 3u))) & 255u; }

// Exactly synmov::linear_to_srgb8. Values below 2^-13 encode to 0; [2^-13, 1) is cut into
// buckets of 2^15 consecutive float bit patterns (1/256 of an octave), each holding at most one
// encode threshold (checked when the table is built), and bucket(b) is the byte at the bucket's
// start: one table read and one threshold comparison give the exact byte.
uint encode_srgb8(float x) {
  if (!(x >= SYNMOV_SRGB_ZERO_BELOW)) return 0u;  // also NaN
  if (x >= 1.0) return 255u;
  uint k = bucket((floatBitsToUint(x) - floatBitsToUint(SYNMOV_SRGB_ZERO_BELOW)) >> 15u);
  return k + uint(k < 255u && x >= enc(k + 1u));  // enc(256) does not exist
}

// a.x b.x + a.y b.y + a.z b.z, summed left to right as docs/shading.md and the software
// renderer do. GLSL's dot() is not used: llvmpipe sums its products in the opposite order
// ((z + y) + x; measured: with dot() about 1 pixel in 10^5 differed from the software
// renderer by one sRGB level, with this function none in the golden scenes).
float dot3(vec3 a, vec3 b) {
  precise float xy = a.x * b.x + a.y * b.y;
  precise float xyz = xy + a.z * b.z;
  return xyz;
}

// Irradiance of light l at p with unit normal n and baked visibility V, in the operation order
// of docs/shading.md (a separate step per light: masked lights go to `full` only).
vec3 light_contribution(uint l, vec3 p, vec3 n, float V) {
  precise vec4 lpos = light_data[3u * l];  // .w = inv_radius2
  precise vec3 intensity = light_data[3u * l + 1u].xyz;
  precise vec3 att = light_data[3u * l + 2u].xyz;
  precise vec3 to_light = lpos.xyz - p;
  precise float d = sqrt(dot3(to_light, to_light));
  precise vec3 L = to_light / d;
  precise float cosine = max(0.0, dot3(n, L));
  precise float denom = (att.x + att.y * d) + att.z * (d * d);
  precise float r2 = (d * d) * lpos.w;
  precise float f = max(0.0, 1.0 - r2 * r2);
  precise float k = ((cosine / denom) * (f * f)) * V;
  precise vec3 contribution = intensity * k;
  return contribution;
}

// x limited to [0, 1] by explicit comparisons (a NaN becomes 0), as docs/shading.md writes it;
// GLSL's clamp() leaves NaN handling to the implementation.
vec3 clamp01(vec3 x) {
  precise vec3 lo = vec3(x.r > 0.0 ? x.r : 0.0, x.g > 0.0 ? x.g : 0.0, x.b > 0.0 ? x.b : 0.0);
  precise vec3 hi = vec3(lo.r < 1.0 ? lo.r : 1.0, lo.g < 1.0 ? lo.g : 1.0, lo.b < 1.0 ? lo.b : 1.0);
  return hi;
}
#endif

void main() {
#if SYNMOV_SHADE
  precise vec3 n = v_normal / sqrt(dot3(v_normal, v_normal));
  if (!gl_FrontFacing) n = -n;

  // Baked light: bilinear weights and the four texels' visibility bits (chart batches), or
  // the batch's indirect light and factors (chart -1).
  uint b00 = 0u, b10 = 0u, b01 = 0u, b11 = 0u;
  precise float w00 = 0.0, w10 = 0.0, w01 = 0.0, w11 = 0.0;
  precise vec3 E = u_indirect;
  if (u_chart >= 0) {
    int W = u_chart_size.x, H = u_chart_size.y;
    float wmax = float(W - 1), hmax = float(H - 1);
    precise float s = v_lightmap.x - 0.5;
    precise float t = v_lightmap.y - 0.5;
    s = (s > 0.0) ? s : 0.0;
    s = (s < wmax) ? s : wmax;
    t = (t > 0.0) ? t : 0.0;
    t = (t < hmax) ? t : hmax;
    precise float fi = floor(s);
    precise float fj = floor(t);
    int i0 = int(fi), j0 = int(fj);
    precise float fs = s - fi;
    precise float ft = t - fj;
    int i1 = min(i0 + 1, W - 1), j1 = min(j0 + 1, H - 1);
    w00 = (1.0 - fs) * (1.0 - ft);
    w10 = fs * (1.0 - ft);
    w01 = (1.0 - fs) * ft;
    w11 = fs * ft;
    int r0 = u_chart + j0 * W, r1 = u_chart + j1 * W;
    b00 = texelFetch(u_chart_visible, r0 + i0).r;
    b10 = texelFetch(u_chart_visible, r0 + i1).r;
    b01 = texelFetch(u_chart_visible, r1 + i0).r;
    b11 = texelFetch(u_chart_visible, r1 + i1).r;
    precise vec3 I00 = texelFetch(u_chart_indirect, r0 + i0).rgb;
    precise vec3 I10 = texelFetch(u_chart_indirect, r0 + i1).rgb;
    precise vec3 I01 = texelFetch(u_chart_indirect, r1 + i0).rgb;
    precise vec3 I11 = texelFetch(u_chart_indirect, r1 + i1).rgb;
    E = ((I00 * w00 + I10 * w10) + I01 * w01) + I11 * w11;
  }

  precise vec3 full = u_ambient + E;  // the pixel with nobody's shadow
  precise vec3 irr = full;            // the pixel as rendered
  uint lost = 0u;
  uint shadowed = 0u;
  if (u_shadowed != 0) shadowed = texelFetch(u_shadow_mask, ivec2(gl_FragCoord.xy), 0).r;
  for (uint l = 0u; l < u_light_count; ++l) {
    precise float V = 1.0;  // lights l >= 16 have no baked visibility
    if (l < SYNMOV_MAX_BAKED_LIGHTS_U) {
      if (((u_light_mask >> l) & 1u) == 0u) continue;  // V = 0 on the whole batch
      if (u_chart >= 0) {
        precise float v00 = float((b00 >> l) & 1u) * w00;
        precise float v10 = float((b10 >> l) & 1u) * w10;
        precise float v01 = float((b01 >> l) & 1u) * w01;
        precise float v11 = float((b11 >> l) & 1u) * w11;
        V = ((v00 + v10) + v01) + v11;
      } else {
        V = u_light_factor[l];
      }
    }
    precise vec3 c_l = light_contribution(l, v_world, n, V);
    full += c_l;
    // A light whose shadow covers the pixel is left out of the rendered colour (subtractive
    // shadows) and recorded as lost where it would have lit the pixel.
    if (l < SYNMOV_MAX_SHADOW_LIGHTS && ((shadowed >> l) & 1u) != 0u) {
      if (c_l.r > 0.0 || c_l.g > 0.0 || c_l.b > 0.0) lost |= 1u << l;
    } else {
      irr += c_l;
    }
  }
  precise vec3 albedo = u_albedo;
  if (u_has_texture != 0) {
    ivec2 size = textureSize(u_texture, 0);
    // Nearest texel, repeat wrap: texel i covers u in [i/w, (i+1)/w).
    ivec2 ij = ivec2(floor(v_uv * vec2(size)));
    ij = ((ij % size) + size) % size;
    uvec3 t = texelFetch(u_texture, ij, 0).rgb;
    albedo = albedo * vec3(dec(t.r), dec(t.g), dec(t.b));
  }
  precise vec3 c = clamp01(albedo * irr);
  o_rgb = vec4(float(encode_srgb8(c.r)), float(encode_srgb8(c.g)), float(encode_srgb8(c.b)),
               255.0) / 255.0;
  o_shadow = 0u;
  if (shadowed != 0u) {
    precise vec3 cf = clamp01(albedo * full);
    precise float Sf = (cf.r + cf.g) + cf.b;
    precise float Sc = (c.r + c.g) + c.b;
    precise float keep = SYNMOV_SHADOW_KEEP * Sf;
    bool darkened = lost != 0u && Sf > 0.0 && Sc <= keep;
    o_shadow = lost | (darkened ? 0x10000u : 0u);
  }
#else
  o_rgb = vec4(0.0);
#endif
  o_depth = 1.0 / gl_FragCoord.w;
  o_ids = u_ids;
}
)glsl";

// Shadow volume pass: coverage and depth only (colour writes are off); the stencil does the work.
const char* const kVolumeFragmentShader = R"glsl(#version 450 core
void main() {}
)glsl";

// Records a light's bit into the mask attachment (draw buffer 3, with logic op OR) where the
// stencil test lets the full-screen triangle pair through.
const char* const kMaskFragmentShader = R"glsl(#version 450 core
layout(location = 3) out uint o_mask;
uniform uint u_bit;
void main() { o_mask = u_bit; }
)glsl";

}  // namespace synmov::gl
