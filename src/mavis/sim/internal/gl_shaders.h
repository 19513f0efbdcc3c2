#pragma once

// GLSL sources of GlRenderer (GLSL 3.30 core, so that an OpenGL 3.3 driver runs them too).

namespace mavis::sim::internal {

// Camera pass: positions in the mesh frame M; the matrices take them to the camera (clip) and to
// the sun's shadow map.
inline constexpr const char* kSceneVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_clip_from_model;
uniform mat4 u_cam_from_model;
uniform mat3 u_cam_normal;
uniform mat4 u_light_from_model;
out vec3 v_normal_cam;
out vec3 v_pos_cam;
out vec2 v_uv;
out vec4 v_light;
void main() {
  vec4 p = vec4(a_position, 1.0);
  v_pos_cam = (u_cam_from_model * p).xyz;
  v_normal_cam = u_cam_normal * a_normal;
  v_uv = a_uv;
  v_light = u_light_from_model * p;
  gl_Position = u_clip_from_model * p;
}
)";

// gl_FragCoord.w is 1 / w_clip = 1 / z_cam: affine in screen space, so exact for planes.
inline constexpr const char* kSceneFragmentShader = R"(#version 330 core
in vec3 v_normal_cam;
in vec3 v_pos_cam;
in vec2 v_uv;
in vec4 v_light;
uniform sampler2D u_texture;
uniform sampler2DShadow u_shadow_map;
uniform int u_has_texture;
uniform int u_shadows;
uniform int u_grey;
uniform vec3 u_albedo;
uniform vec3 u_sun_cam;
uniform float u_sun;
uniform float u_ambient;
uniform float u_gain;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_inverse_depth;
void main() {
  vec3 n = normalize(v_normal_cam);
  if (dot(n, v_pos_cam) > 0.0) n = -n;
  float lambert = max(dot(n, u_sun_cam), 0.0);
  float lit = 1.0;
  if (u_shadows != 0 && lambert > 0.0) {
    vec3 s = v_light.xyz / v_light.w * 0.5 + 0.5;
    lit = texture(u_shadow_map, vec3(s.xy, s.z - 0.002));
  }
  vec3 base = u_albedo;
  if (u_has_texture != 0) base *= texture(u_texture, v_uv).rgb;
  vec3 c = base * (u_ambient + u_sun * lambert * lit) * u_gain;
  if (u_grey != 0) c = vec3(dot(c, vec3(0.299, 0.587, 0.114)));
  o_colour = vec4(c, 1.0);
  o_inverse_depth = gl_FragCoord.w;
}
)";

inline constexpr const char* kShadowVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_light_from_model;
void main() { gl_Position = u_light_from_model * vec4(a_position, 1.0); }
)";

inline constexpr const char* kShadowFragmentShader = R"(#version 330 core
void main() {}
)";

}  // namespace mavis::sim::internal
