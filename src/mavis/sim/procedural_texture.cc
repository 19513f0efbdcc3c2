#include "mavis/sim/procedural_texture.h"

#include <array>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/sim/internal/texture_kinds.h"

namespace mavis::sim {
namespace {

constexpr std::array<std::pair<TextureKind, std::string_view>, 9> kKindNames = {{
    {TextureKind::kNoise, "noise"},
    {TextureKind::kBrick, "brick"},
    {TextureKind::kWood, "wood"},
    {TextureKind::kCarpet, "carpet"},
    {TextureKind::kTiles, "tiles"},
    {TextureKind::kPoster, "poster"},
    {TextureKind::kGrass, "grass"},
    {TextureKind::kAsphalt, "asphalt"},
    {TextureKind::kPlain, "plain"},
}};

}  // namespace

std::string_view TextureKindName(TextureKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) return name;
  }
  MAVIS_CHECK(false, "unknown TextureKind {}", static_cast<int>(kind));
  return {};
}

std::optional<TextureKind> ParseTextureKind(std::string_view name) {
  for (const auto& [k, n] : kKindNames) {
    if (n == name) return k;
  }
  return std::nullopt;
}

std::vector<TextureKind> AllTextureKinds() {
  std::vector<TextureKind> kinds;
  for (const auto& entry : kKindNames) kinds.push_back(entry.first);
  return kinds;
}

void ProceduralTextureOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(width_px, 16);
  MAVIS_CHECK_OPTION_LE(width_px, 8192);
  MAVIS_CHECK_OPTION_GE(height_px, 16);
  MAVIS_CHECK_OPTION_LE(height_px, 8192);
  MAVIS_CHECK_OPTION_GT(texels_per_metre, 0.0);
}

cv::Mat BakeProceduralTexture(const ProceduralTextureOptions& options) {
  options.Check();
  // The kind is mixed into the stream so that two kinds with one seed are unrelated.
  Rng rng = Rng(options.seed).Fork(static_cast<std::uint64_t>(options.kind));
  const internal::TextureCanvas canvas{options.width_px, options.height_px,
                                       options.texels_per_metre};
  switch (options.kind) {
    case TextureKind::kNoise:
      return internal::BakeNoiseTexture(canvas, rng);
    case TextureKind::kBrick:
      return internal::BakeBrickTexture(canvas, rng);
    case TextureKind::kWood:
      return internal::BakeWoodTexture(canvas, rng);
    case TextureKind::kCarpet:
      return internal::BakeCarpetTexture(canvas, rng);
    case TextureKind::kTiles:
      return internal::BakeTilesTexture(canvas, rng);
    case TextureKind::kPoster:
      return internal::BakePosterTexture(canvas, rng);
    case TextureKind::kGrass:
      return internal::BakeGrassTexture(canvas, rng);
    case TextureKind::kAsphalt:
      return internal::BakeAsphaltTexture(canvas, rng);
    case TextureKind::kPlain:
      return internal::BakePlainTexture(canvas, rng);
  }
  MAVIS_CHECK(false, "unknown TextureKind {}", static_cast<int>(options.kind));
  return {};
}

Texture MakeProceduralTexture(const std::string& name, const ProceduralTextureOptions& options) {
  return Texture{name, BakeProceduralTexture(options)};
}

Texture LoadImageTexture(const std::string& name, const std::filesystem::path& path) {
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(path, 0, "cannot read image texture");
  if (image.depth() != CV_8U) {
    throw InputError(path, 0, "image texture must have 8 bits per channel");
  }
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  if (image.channels() == 2) cv::extractChannel(image, image, 0);  // grey + alpha
  MAVIS_CHECK(image.channels() == 1 || image.channels() == 3);
  return Texture{name, image};
}

}  // namespace mavis::sim
