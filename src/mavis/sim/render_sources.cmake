# Scenes, textures, rendering and ray casting (owner: render). Included by CMakeLists.txt.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)

set(MAVIS_SIM_RENDER_SRCS
  camera_renderer.cc
  embree_ray_caster.cc
  gl_renderer.cc
  internal/egl_context.cc
  internal/scene_parts.cc
  internal/texture_kinds.cc
  internal/texture_noise.cc
  mesh_loader.cc
  mesh_primitives.cc
  procedural_texture.cc
  scene_builder.cc
  scene_generators.cc
  scene_markers.cc
  scene_yaml.cc
  sensor_effects.cc
)
set(MAVIS_SIM_RENDER_DEPS
  OpenGL::OpenGL OpenGL::EGL embree assimp::assimp yaml-cpp opencv_imgcodecs spdlog::spdlog)
