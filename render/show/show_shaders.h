// GLSL 3.30 core sources of the show renderer, embedded so that nothing has to be found on disk
// at run time. Internal to render/show.
#pragma once

#include <string_view>

namespace swan::render::internal {

// The sky and the ground in one pass over a coarse grid of screen cells covering the viewport
// (kSkyGridColumns x kSkyGridRows, two triangles each, from gl_VertexID alone). Each grid
// vertex's viewing ray (from the camera basis, exactly as the projection matrix maps it) is
// either above the horizon (a gradient from the horizon's glow up to the zenith) or hits z = 0
// (the ground, fading into the horizon with distance); pixels interpolate the vertex colours.
// Per-pixel evaluation would cost llvmpipe most of the frame budget; the colours vary so slowly
// that the grid is indistinguishable, and near the horizon the hazy ground and the sky's glow
// are almost the same colour.
inline constexpr int kSkyGridColumns = 16;
inline constexpr int kSkyGridRows = 12;
inline constexpr std::string_view kSkyVertex = R"(#version 330 core
const int kColumns = 16;
const int kRows = 12;
const vec2 kCorners[6] = vec2[6](vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0),
                                 vec2(0.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0));
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform vec3 u_right;
uniform vec3 u_up;
uniform vec2 u_half_extent;  // tan(fov / 2) * aspect, tan(fov / 2)
uniform vec3 u_zenith;
uniform vec3 u_horizon;
uniform vec3 u_ground;
uniform float u_fog_m;
uniform int u_show_ground;
out vec3 v_colour;
void main() {
  int cell = gl_VertexID / 6;
  vec2 grid = vec2(float(cell % kColumns), float(cell / kColumns)) + kCorners[gl_VertexID % 6];
  vec2 ndc = grid / vec2(float(kColumns), float(kRows)) * 2.0 - 1.0;
  vec3 ray = normalize(u_forward + ndc.x * u_half_extent.x * u_right +
                       ndc.y * u_half_extent.y * u_up);
  if (u_show_ground != 0 && ray.z < 0.0 && u_eye.z > 0.0) {
    float distance_m = u_eye.z / -ray.z;
    float haze = 1.0 - exp(-distance_m / u_fog_m);
    v_colour = mix(u_ground, u_horizon * 0.7, haze);
  } else {
    v_colour = mix(u_horizon, u_zenith, sqrt(clamp(ray.z, 0.0, 1.0)));
  }
  gl_Position = vec4(ndc, 0.0, 1.0);
}
)";

inline constexpr std::string_view kSkyFragment = R"(#version 330 core
in vec3 v_colour;
out vec4 frag_colour;
void main() { frag_colour = vec4(v_colour, 1.0); }
)";

// Pads: two triangles per pad on z = 0, built once per show (not instanced: llvmpipe pays a
// fixed cost per instance that 2000 small pads would multiply).
inline constexpr std::string_view kPadVertex = R"(#version 330 core
layout(location = 0) in vec4 a_position_local;  // world x, y on z = 0; the corner in [-1, 1]^2
uniform mat4 u_view_proj;
out vec2 v_local;
void main() {
  v_local = a_position_local.zw;
  gl_Position = u_view_proj * vec4(a_position_local.xy, 0.0, 1.0);
}
)";

// A pad is a dim square with a brighter rim, antialiased over about one pixel.
inline constexpr std::string_view kPadFragment = R"(#version 330 core
in vec2 v_local;
out vec4 frag_colour;
uniform vec3 u_fill;
uniform vec3 u_rim;
void main() {
  float edge = max(abs(v_local.x), abs(v_local.y));
  float pixel = max(fwidth(edge), 1e-4);
  float rim = smoothstep(0.72 - pixel, 0.72 + pixel, edge);
  float coverage = 1.0 - smoothstep(1.0 - pixel, 1.0, edge);
  frag_colour = vec4(mix(u_fill, u_rim, rim), coverage);
}
)";

// Coloured lines (the volume box and the trails).
inline constexpr std::string_view kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_rgba;
uniform mat4 u_view_proj;
out vec4 v_rgba;
void main() {
  v_rgba = a_rgba;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
)";

inline constexpr std::string_view kLineFragment = R"(#version 330 core
in vec4 v_rgba;
out vec4 frag_colour;
void main() { frag_colour = v_rgba; }
)";

// Drones: one point sprite per drone (a single non-instanced draw: llvmpipe's per-instance and
// per-triangle costs would dominate otherwise), centred on the drone's projected position and
// sized in pixels: the body's projected radius, at least u_min_radius_px, the halo a multiple
// of it, capped by the largest point size the GL supports. (Points are culled by their centre,
// so a halo whose drone is just outside the picture is not drawn.)
inline constexpr std::string_view kDroneVertex = R"(#version 330 core
layout(location = 0) in vec4 a_position_glow;  // world xyz; w = 1 with halo, 0 dark body
layout(location = 1) in vec3 a_colour;
uniform mat4 u_view_proj;
uniform vec2 u_viewport_px;
uniform float u_focal;  // projection[1][1] = 1 / tan(fov / 2)
uniform float u_radius_m;
uniform float u_min_radius_px;
uniform float u_glow_factor;
uniform float u_glow_strength;
uniform float u_max_point_px;
flat out float v_body_px;
flat out float v_halo_px;
flat out vec3 v_colour;
flat out float v_glows;
flat out float v_glow_scale;
// The halo's brightness at fraction s of its radius: a soft exponential that a window takes
// smoothly to zero at the rim.
float Falloff(float s) { return (1.0 - s) * sqrt(1.0 - s) * exp(-1.2 * s); }
void main() {
  vec4 clip = u_view_proj * vec4(a_position_glow.xyz, 1.0);
  float w = max(clip.w, 1e-6);
  float body = max(u_radius_m * u_focal * 0.5 * u_viewport_px.y / w, u_min_radius_px);
  float halo = a_position_glow.w > 0.5 ? body * u_glow_factor : body + 1.0;
  halo = min(halo, 0.5 * u_max_point_px);
  body = min(body, halo);
  gl_PointSize = 2.0 * halo;
  v_body_px = body;
  v_halo_px = halo;
  v_colour = a_colour;
  v_glows = a_position_glow.w;
  // Normalised so that the halo is u_glow_strength bright at the body's edge.
  v_glow_scale = u_glow_strength / Falloff(min(body / halo, 0.99));
  gl_Position = clip;
}
)";

// An impostor sphere: the body is shaded as a sphere seen head-on (an LED drone glows brighter
// and whiter towards its centre), with a soft edge of about one pixel; around a lit body a halo
// in its colour, as bright as u_glow_strength at the body's edge, falls off smoothly to zero at
// the quad's edge. Output is premultiplied: the
// body covers what is behind it, the halo only adds light.
inline constexpr std::string_view kDroneFragment = R"(#version 330 core
flat in float v_body_px;
flat in float v_halo_px;
flat in vec3 v_colour;
flat in float v_glows;
flat in float v_glow_scale;
out vec4 frag_colour;
void main() {
  float d = length((gl_PointCoord - 0.5) * (2.0 * v_halo_px));
  if (d >= v_halo_px) discard;
  float coverage = clamp(v_body_px - d + 0.5, 0.0, 1.0);
  float r = min(d / v_body_px, 1.0);
  float facing = sqrt(max(1.0 - r * r, 0.0));
  if (v_glows > 0.5) {
    vec3 body = mix(v_colour * (0.75 + 0.25 * facing), vec3(1.0), 0.5 * facing * facing * facing);
    float s = d / v_halo_px;
    float glow = v_glow_scale * (1.0 - s) * sqrt(1.0 - s) * exp(-1.2 * s);
    frag_colour = vec4(body * coverage + v_colour * glow * (1.0 - coverage), coverage);
  } else {
    vec3 body = v_colour * (0.6 + 0.4 * facing);
    frag_colour = vec4(body * coverage, coverage);
  }
}
)";

}  // namespace swan::render::internal
