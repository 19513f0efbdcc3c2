#include "mavis/sim/scene_yaml.h"

#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/sim/mesh_loader.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/scene_generators.h"

namespace mavis::sim {
namespace {

// Typed access to YAML nodes whose errors carry file:line (yaml-cpp marks are 0-based).
class Reader {
 public:
  explicit Reader(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    throw InputError(path_, node.Mark().line + 1, message);
  }

  void CheckMap(const YAML::Node& node, const std::string& what,
                const std::vector<std::string>& known) const {
    if (!node.IsMap()) Fail(node, fmt::format("{} must be a map", what));
    for (const auto& entry : node) {
      const std::string key = entry.first.as<std::string>();
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        Fail(entry.first,
             fmt::format("unknown key '{}' in {}; known: {}", key, what, fmt::join(known, ", ")));
      }
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& key,
                      const std::string& what) const {
    const YAML::Node node = map[key];
    if (!node) Fail(map, fmt::format("{} needs '{}'", what, key));
    return node;
  }

  template <typename T>
  T As(const YAML::Node& node, const std::string& key, const char* type) const {
    if (!node.IsScalar()) Fail(node, fmt::format("'{}' must be {}", key, type));
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(node, fmt::format("'{}' must be {}, got '{}'", key, type, node.Scalar()));
    }
  }

  std::string String(const YAML::Node& map, const std::string& key, const std::string& what) const {
    return As<std::string>(Required(map, key, what), key, "a string");
  }
  double Double(const YAML::Node& map, const std::string& key, double fallback) const {
    return map[key] ? As<double>(map[key], key, "a number") : fallback;
  }
  double PositiveDouble(const YAML::Node& map, const std::string& key, double fallback) const {
    const double v = Double(map, key, fallback);
    if (!(v > 0.0))
      Fail(map[key] ? map[key] : map, fmt::format("'{}' must be > 0, got {}", key, v));
    return v;
  }
  std::uint64_t Seed(const YAML::Node& map, const std::string& key) const {
    return map[key] ? As<std::uint64_t>(map[key], key, "a non-negative integer") : 1;
  }
  bool Bool(const YAML::Node& map, const std::string& key, bool fallback) const {
    return map[key] ? As<bool>(map[key], key, "true or false") : fallback;
  }

  Eigen::VectorXd Vector(const YAML::Node& map, const std::string& key, int size,
                         const Eigen::VectorXd& fallback) const {
    const YAML::Node node = map[key];
    if (!node) return fallback;
    if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
      Fail(node, fmt::format("'{}' must be a list of {} numbers", key, size));
    }
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = As<double>(node[i], key, "a list of numbers");
    return v;
  }

  std::filesystem::path File(const YAML::Node& map, const std::string& key,
                             const std::string& what) const {
    const std::filesystem::path file = String(map, key, what);
    return file.is_absolute() ? file : path_.parent_path() / file;
  }

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct TextureEntry {
  int index;
  Eigen::Vector2d size_m;
};

}  // namespace

Scene ParseSceneYaml(const std::string& text, const std::filesystem::path& path) {
  const Reader r(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw InputError(path, 0, "empty scene file");
  r.CheckMap(root, "scene", {"name", "base", "lighting", "textures", "materials", "meshes"});

  Scene base_scene;
  if (const YAML::Node base = root["base"]) {
    r.CheckMap(base, "base", {"generator", "seed", "texel_scale"});
    SceneGeneratorOptions o;
    o.seed = r.Seed(base, "seed");
    o.texel_scale = r.PositiveDouble(base, "texel_scale", 1.0);
    const std::string generator = r.String(base, "generator", "base");
    try {
      base_scene = MakeBuiltinScene(generator, o);
    } catch (const InvalidOptions& e) {
      r.Fail(base, e.what());
    }
  }
  SceneBuilder b(root["name"] ? r.String(root, "name", "scene") : base_scene.name);
  std::map<std::string, TextureEntry> textures;
  std::map<std::string, int> materials;
  for (Texture& t : base_scene.textures) b.AddTexture(std::move(t));
  for (size_t i = 0; i < base_scene.materials.size(); ++i) {
    const Material& m = base_scene.materials[i];
    materials[m.name] = b.AddMaterial(m.name, m.texture, m.albedo);
  }
  for (Mesh& m : base_scene.meshes) {
    const std::string name = m.name;
    const int material = m.material;
    const SE3d pose = m.T_world_mesh;
    const bool moving = m.moving;
    b.AddMesh(name, std::move(m), material, pose, moving);
  }
  b.lighting() = base_scene.lighting;

  if (const YAML::Node lighting = root["lighting"]) {
    r.CheckMap(lighting, "lighting",
               {"sun_direction", "sun_intensity", "ambient_intensity", "shadows"});
    Lighting& l = b.lighting();
    const Eigen::Vector3d sun = r.Vector(lighting, "sun_direction", 3, l.sun_direction_world);
    if (sun.norm() < 1e-9) r.Fail(lighting["sun_direction"], "'sun_direction' must not be zero");
    l.sun_direction_world = sun.normalized();
    l.sun_intensity = r.Double(lighting, "sun_intensity", l.sun_intensity);
    l.ambient_intensity = r.Double(lighting, "ambient_intensity", l.ambient_intensity);
    l.shadows = r.Bool(lighting, "shadows", l.shadows);
  }

  if (const YAML::Node list = root["textures"]) {
    if (!list.IsSequence()) r.Fail(list, "'textures' must be a list");
    for (const YAML::Node& t : list) {
      r.CheckMap(t, "texture", {"name", "kind", "seed", "size_m", "texels_per_metre", "file"});
      const std::string name = r.String(t, "name", "texture");
      if (textures.count(name)) r.Fail(t, fmt::format("texture '{}' defined twice", name));
      const Eigen::Vector2d size = r.Vector(t, "size_m", 2, Eigen::Vector2d(1, 1));
      if (size.minCoeff() <= 0) r.Fail(t["size_m"], "'size_m' must be positive");
      if (t["file"]) {
        if (t["kind"] || t["seed"] || t["texels_per_metre"]) {
          r.Fail(t, fmt::format("texture '{}' has a file: kind, seed and texels_per_metre are for "
                                "procedural textures",
                                name));
        }
        const std::filesystem::path file = r.File(t, "file", "texture");
        try {
          textures[name] = {b.AddTexture(LoadImageTexture(name, file)), size};
        } catch (const InputError& e) {
          r.Fail(t["file"], e.what());
        }
        continue;
      }
      const std::string kind_name = r.String(t, "kind", fmt::format("texture '{}'", name));
      const auto kind = ParseTextureKind(kind_name);
      if (!kind) {
        std::vector<std::string> names;
        for (TextureKind k : AllTextureKinds()) names.emplace_back(TextureKindName(k));
        r.Fail(t["kind"], fmt::format("unknown texture kind '{}'; known: {}", kind_name,
                                      fmt::join(names, ", ")));
      }
      ProceduralTextureOptions o;
      o.kind = *kind;
      o.seed = r.Seed(t, "seed");
      const double density = r.PositiveDouble(t, "texels_per_metre", 256.0);
      o.width_px = static_cast<int>(std::lround(size.x() * density));
      o.height_px = static_cast<int>(std::lround(size.y() * density));
      o.texels_per_metre = density;
      if (o.width_px < 16 || o.height_px < 16 || o.width_px > 8192 || o.height_px > 8192) {
        r.Fail(t, fmt::format("texture '{}' would be {}x{} texels; size_m * texels_per_metre "
                              "must be in [16, 8192]",
                              name, o.width_px, o.height_px));
      }
      textures[name] = {b.AddProceduralTexture(name, o), size};
    }
  }

  std::map<int, Eigen::Vector2d> material_extent;  // material -> texture size in metres
  if (const YAML::Node list = root["materials"]) {
    if (!list.IsSequence()) r.Fail(list, "'materials' must be a list");
    for (const YAML::Node& m : list) {
      r.CheckMap(m, "material", {"name", "texture", "albedo"});
      const std::string name = r.String(m, "name", "material");
      if (materials.count(name)) r.Fail(m, fmt::format("material '{}' defined twice", name));
      int texture = -1;
      Eigen::Vector2d extent(1, 1);
      if (m["texture"]) {
        const std::string t = r.String(m, "texture", "material");
        const auto it = textures.find(t);
        if (it == textures.end()) r.Fail(m["texture"], fmt::format("unknown texture '{}'", t));
        texture = it->second.index;
        extent = it->second.size_m;
      }
      const Eigen::Vector3d albedo = r.Vector(m, "albedo", 3, Eigen::Vector3d(1, 1, 1));
      if (albedo.minCoeff() < 0) r.Fail(m["albedo"], "'albedo' must not be negative");
      const int index = b.AddMaterial(name, texture, albedo.cast<float>());
      materials[name] = index;
      material_extent[index] = extent;
    }
  }

  if (const YAML::Node list = root["meshes"]) {
    if (!list.IsSequence()) r.Fail(list, "'meshes' must be a list");
    for (const YAML::Node& m : list) {
      r.CheckMap(m, "mesh",
                 {"name", "primitive", "size", "radius", "height", "segments", "file", "scale",
                  "material", "position", "rotation_rpy_deg", "moving", "uv_offset_m"});
      const std::string name = r.String(m, "name", "mesh");
      const std::string material_name = r.String(m, "material", fmt::format("mesh '{}'", name));
      const auto mat = materials.find(material_name);
      if (mat == materials.end()) {
        r.Fail(m["material"], fmt::format("unknown material '{}'", material_name));
      }
      UvMapping uv;
      if (const auto e = material_extent.find(mat->second); e != material_extent.end()) {
        uv.texture_size_m = e->second;
      }
      uv.offset_m = r.Vector(m, "uv_offset_m", 2, Eigen::Vector2d::Zero());
      const Eigen::Vector3d position = r.Vector(m, "position", 3, Eigen::Vector3d::Zero());
      const Eigen::Vector3d rpy =
          r.Vector(m, "rotation_rpy_deg", 3, Eigen::Vector3d::Zero()) * (std::numbers::pi / 180.0);
      const SE3d pose = PoseFromRpy(position, rpy.x(), rpy.y(), rpy.z());
      const bool moving = r.Bool(m, "moving", false);
      const std::string primitive = r.String(m, "primitive", fmt::format("mesh '{}'", name));
      const auto positive_vector = [&](int n) {
        r.Required(m, "size", primitive);
        const Eigen::VectorXd s = r.Vector(m, "size", n, Eigen::VectorXd());
        if (s.minCoeff() <= 0) r.Fail(m["size"], "'size' must be positive");
        return s;
      };
      if (primitive == "box") {
        b.AddMesh(name, MakeBox(positive_vector(3), uv), mat->second, pose, moving);
      } else if (primitive == "quad") {
        b.AddMesh(name, MakeQuad(positive_vector(2), uv), mat->second, pose, moving);
      } else if (primitive == "cylinder") {
        r.Required(m, "radius", "cylinder");
        r.Required(m, "height", "cylinder");
        const int segments =
            m["segments"] ? r.As<int>(m["segments"], "segments", "an integer") : 32;
        if (segments < 3) r.Fail(m["segments"], "'segments' must be >= 3");
        b.AddMesh(name,
                  MakeCylinder(r.PositiveDouble(m, "radius", 1), r.PositiveDouble(m, "height", 1),
                               segments, uv),
                  mat->second, pose, moving);
      } else if (primitive == "file") {
        MeshLoadOptions o;
        o.scale = r.PositiveDouble(m, "scale", 1.0);
        std::vector<Mesh> parts;
        try {
          parts = LoadMeshFile(r.File(m, "file", "mesh"), o);
        } catch (const InputError& e) {
          r.Fail(m["file"], e.what());
        }
        for (size_t i = 0; i < parts.size(); ++i) {
          b.AddMesh(parts.size() == 1 ? name : fmt::format("{}/{}", name, i), std::move(parts[i]),
                    mat->second, pose, moving);
        }
      } else {
        r.Fail(m["primitive"], fmt::format("unknown primitive '{}'; known: box, quad, cylinder, "
                                           "file",
                                           primitive));
      }
    }
  }
  return std::move(b).Build();
}

Scene LoadSceneYaml(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open scene file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseSceneYaml(text.str(), path);
}

}  // namespace mavis::sim
