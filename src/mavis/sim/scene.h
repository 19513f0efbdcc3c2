#pragma once

// Scene: the static and moving geometry of a simulated world, as textured triangle meshes in the
// world frame W (z up, metres). Producers: the built-in generators (room, floor, arena,
// structure), the YAML scene description and mesh files. Consumers: the OpenGL renderer (camera
// images, depth) and the Embree ray caster (sonar, visibility, coverage).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/geometry/se3.h"

namespace mavis::sim {

// An image texture. Procedural textures are baked into images at generation time, with enough
// texels per metre for the closest expected camera; mip-mapping filters them for far views.
struct Texture {
  std::string name;
  cv::Mat image;  // CV_8UC3 (BGR, OpenCV order) or CV_8UC1; sRGB-encoded
};

struct Material {
  std::string name;
  int texture = -1;                             // index into Scene::textures, -1 = none
  Eigen::Vector3f albedo = {0.7f, 0.7f, 0.7f};  // linear RGB multiplier of the texture
};

// A triangle mesh in its own frame M, placed in the world by T_world_mesh. Meshes marked
// `moving` (targets, other vehicles) get their pose updated by the world each step; the others
// never move, so renderers and ray casters may bake them.
struct Mesh {
  std::string name;
  std::vector<Eigen::Vector3f> vertices;   // metres, in M
  std::vector<Eigen::Vector3f> normals;    // per vertex, unit; empty = flat shading from faces
  std::vector<Eigen::Vector2f> uvs;        // per vertex texture coordinates (repeat wrap)
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from the front
  int material = 0;                        // index into Scene::materials
  SE3d T_world_mesh;
  bool moving = false;
};

struct Lighting {
  Eigen::Vector3d sun_direction_world = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();  // to sun
  double sun_intensity = 0.7;
  double ambient_intensity = 0.45;
  bool shadows = false;
};

struct Scene {
  std::string name;
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  Lighting lighting;

  // Axis-aligned bounds of all meshes in the world at their current poses.
  Eigen::AlignedBox3d Bounds() const;
  int num_triangles() const;
};

}  // namespace mavis::sim
