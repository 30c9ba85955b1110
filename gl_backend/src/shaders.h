// GLSL sources of the backend (docs/gl-backend.md explains each choice).
#pragma once

namespace synmov::gl {

/// Passes DrawVertex::clip straight to gl_Position: no matrix maths on the GPU, so both
/// backends start from the same float clip coordinates.
extern const char* const kVertexShader;
/// Shading of lib.h / docs/shading.md, sRGB encode by table, metric depth, ids. Has no
/// #version line: the renderer prepends "#version 450 core", SYNMOV_SHADE (0 or 1),
/// SYNMOV_MAX_LIGHTS, SYNMOV_MAX_SHADOW_LIGHTS, SYNMOV_MAX_BAKED_LIGHTS (int and _U uint),
/// SYNMOV_SHADOW_KEEP (kShadowKeepShare, by bit pattern), SYNMOV_SRGB_BUCKETS and
/// SYNMOV_SRGB_ZERO_BELOW. Outputs: 0 sRGB, 1 metric depth, 2 ids, 4 (shading program only)
/// lost | darkened << 16.
extern const char* const kFragmentShader;
/// Fragment shaders of the shadow passes (docs/shadows.md): volumes (no outputs) and the mask
/// recording pass (writes uniform u_bit to location 3).
extern const char* const kVolumeFragmentShader;
extern const char* const kMaskFragmentShader;
/// Texture unit of the shadow mask read by the shading pass.
inline constexpr int kShadowMaskUnit = 1;
/// Texture units of the lightmap chart buffers (visibility R16UI, indirect RGB32F).
inline constexpr int kChartVisibleUnit = 2, kChartIndirectUnit = 3;
/// sRGB encode buckets (see encode_srgb8 in the shader): values below 2^-13 encode to 0, and
/// [2^-13, 1) is split into 13 * 256 buckets of 2^15 float bit patterns.
inline constexpr float kSrgbZeroBelow = 1.0f / 8192.0f;
inline constexpr int kSrgbBuckets = 13 * 256;
/// Lights the shading program holds (size of its uniform block of lights).
inline constexpr int kMaxLights = 1024;

/// Vertex attribute locations (DrawVertex members).
inline constexpr unsigned kAttribClip = 0, kAttribWorld = 1, kAttribNormal = 2, kAttribUv = 3,
                          kAttribLightmap = 4;
/// Uniform block binding points.
inline constexpr unsigned kBindingTables = 0, kBindingLights = 1;
/// Texture unit of the material texture.
inline constexpr int kTextureUnit = 0;

}  // namespace synmov::gl
