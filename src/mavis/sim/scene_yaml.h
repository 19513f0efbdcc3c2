#pragma once

// The YAML scene description: a scene built from a built-in generator and/or listed textures,
// materials and meshes (primitives or mesh files). Every key is checked: unknown keys, missing
// keys, wrong types and unknown names throw InputError naming file:line.
//
//   name: my_scene
//   base: {generator: room, seed: 3, texel_scale: 1.0}   # optional: start from a built-in
//   lighting: {sun_direction: [0.3, 0.2, 1], sun_intensity: 0.7, ambient_intensity: 0.45,
//              shadows: false}
//   textures:
//     - {name: bricks, kind: brick, seed: 2, size_m: [4, 3], texels_per_metre: 200}
//     - {name: photo, file: photo.png, size_m: [1.0, 0.75]}    # image, extent in metres
//   materials:
//     - {name: wall, texture: bricks, albedo: [1, 1, 1]}       # texture optional
//   meshes:
//     - {name: box1, primitive: box, size: [1, 1, 1], material: wall,
//        position: [0, 0, 0.5], rotation_rpy_deg: [0, 0, 30], uv_offset_m: [0, 0]}
//     - {name: post, primitive: cylinder, radius: 0.2, height: 2, segments: 32, material: wall}
//     - {name: sign, primitive: quad, size: [1, 0.75], material: wall}
//     - {name: chair, primitive: file, file: chair.obj, scale: 0.01, material: wall,
//        moving: true}
//
// Texture kinds are the TextureKind names (procedural_texture.h). Relative file paths are
// relative to the YAML file's folder. Primitives map their material's texture at its physical
// extent (size_m).

#include <filesystem>
#include <string>

#include "mavis/sim/scene.h"

namespace mavis::sim {

// Throws InputError(path, line, ...) for any problem in the file, or when it cannot be read.
Scene LoadSceneYaml(const std::filesystem::path& path);

// The same from text; `path` names the text in messages and anchors relative file paths.
Scene ParseSceneYaml(const std::string& text, const std::filesystem::path& path);

}  // namespace mavis::sim
