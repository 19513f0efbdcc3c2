#pragma once

// Procedural textures: seeded generators baked into images (cv::Mat, BGR CV_8UC3) with physical
// scale. Every kind except kPlain is built to give trackable, non-repeating corners at every
// scale a camera may see it: several octaves of noise from a fraction of a metre down to two
// texels are layered over the kind's structure (bricks, planks, tiles, shapes), and all noise is
// modulated so that no two regions of a texture look alike. kPlain is the deliberate exception,
// a nearly uniform surface for low-texture tests.
//
// A texture covers width_px / texels_per_metre by height_px / texels_per_metre metres; scene
// primitives map it with that extent (mesh_primitives.h, texture_size_m). The bake is a pure
// function of the options: the same options give byte-identical images.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/sim/scene.h"

namespace mavis::sim {

enum class TextureKind {
  kNoise,    // multi-scale value + gradient noise in two colours
  kBrick,    // running-bond brick wall with mortar, per-brick colour and dirt
  kWood,     // wooden floor planks with grain
  kCarpet,   // fine-fibre carpet with blotches and a faint pattern
  kTiles,    // square floor tiles with grout, per-tile colour and marbling
  kPoster,   // a poster: random shapes and text-like blobs on paper
  kGrass,    // grass blades over soil patches
  kAsphalt,  // asphalt aggregate with stains and cracks
  kPlain,    // nearly uniform paint: low texture on purpose
};

// "noise", "brick", "wood", "carpet", "tiles", "poster", "grass", "asphalt", "plain".
std::string_view TextureKindName(TextureKind kind);
// nullopt for an unknown name.
std::optional<TextureKind> ParseTextureKind(std::string_view name);
std::vector<TextureKind> AllTextureKinds();

struct ProceduralTextureOptions {
  TextureKind kind = TextureKind::kNoise;
  int width_px = 1024;
  int height_px = 1024;
  double texels_per_metre = 256.0;  // physical scale of bricks, planks, tiles
  std::uint64_t seed = 1;

  void Check() const;  // sizes in [16, 8192], texels_per_metre > 0
  double width_m() const { return width_px / texels_per_metre; }
  double height_m() const { return height_px / texels_per_metre; }
};

// Bakes the texture (BGR, CV_8UC3).
cv::Mat BakeProceduralTexture(const ProceduralTextureOptions& options);

// A named Texture holding the baked image.
Texture MakeProceduralTexture(const std::string& name, const ProceduralTextureOptions& options);

// An image file read with OpenCV (grey stays CV_8UC1, colour becomes BGR CV_8UC3, alpha is
// dropped). Throws InputError naming the file when it cannot be read.
Texture LoadImageTexture(const std::string& name, const std::filesystem::path& path);

}  // namespace mavis::sim
