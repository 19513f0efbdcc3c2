#include "mavis/io/colmap_text_model.h"

#include <map>
#include <set>
#include <string>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/field_reader.h"
#include "mavis/io/internal/rotation_checks.h"
#include "mavis/io/internal/text_file.h"
#include "mavis/io/ply.h"

namespace mavis::io {

namespace fs = std::filesystem;

namespace {

// COLMAP's pixel origin is the top-left corner of the top-left pixel.
constexpr double kColmapPixelShift = 0.5;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::uint32_t ReadId(const FieldReader& f, std::size_t i, const char* what) {
  const std::int64_t id = f.Int64(i);
  if (id < 0 || id > std::numeric_limits<std::uint32_t>::max()) {
    f.Fail(i, fmt::format("{} {} is out of range", what, id));
  }
  return static_cast<std::uint32_t>(id);
}

std::vector<SparseCamera> ReadCameras(const fs::path& path) {
  std::vector<SparseCamera> cameras;
  std::set<std::uint32_t> ids;
  internal::ForEachLine(internal::ReadWholeFile(path), [&](std::string_view line, std::int64_t no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, no, ' ');
    if (f.size() < 4) f.Fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    SparseCamera camera;
    camera.id = ReadId(f, 0, "camera id");
    if (!ids.insert(camera.id).second) f.Fail(0, fmt::format("camera {} appears twice", camera.id));
    const std::string& model = f.String(1);
    const std::int64_t width = f.Int64(2), height = f.Int64(3);
    if (width <= 0 || height <= 0) f.Fail(2, fmt::format("image size {}x{}", width, height));
    camera.width = static_cast<int>(width);
    camera.height = static_cast<int>(height);
    const auto params = [&](std::size_t n) {
      if (f.size() != 4 + n) {
        f.Fail(fmt::format("camera model {} needs {} parameters, got {}", model, n, f.size() - 4));
      }
      std::vector<double> p(n);
      for (std::size_t k = 0; k < n; ++k) p[k] = f.Double(4 + k);
      return p;
    };
    std::vector<double> p;
    if (model == "SIMPLE_PINHOLE") {
      p = params(3);
      camera.fx = camera.fy = p[0];
      camera.cx = p[1];
      camera.cy = p[2];
    } else if (model == "PINHOLE") {
      p = params(4);
      camera.fx = p[0];
      camera.fy = p[1];
      camera.cx = p[2];
      camera.cy = p[3];
    } else if (model == "SIMPLE_RADIAL" || model == "RADIAL") {
      p = params(model == "RADIAL" ? 5 : 4);
      camera.fx = camera.fy = p[0];
      camera.cx = p[1];
      camera.cy = p[2];
      camera.radtan[0] = p[3];
      if (model == "RADIAL") camera.radtan[1] = p[4];
    } else if (model == "OPENCV") {
      p = params(8);
      camera.fx = p[0];
      camera.fy = p[1];
      camera.cx = p[2];
      camera.cy = p[3];
      camera.radtan = Eigen::Vector4d(p[4], p[5], p[6], p[7]);
    } else {
      f.Fail(1, fmt::format("camera model '{}' is not supported (SIMPLE_PINHOLE, PINHOLE, "
                            "SIMPLE_RADIAL, RADIAL, OPENCV)",
                            model));
    }
    if (camera.fx <= 0.0 || camera.fy <= 0.0) f.Fail(4, "focal length must be > 0");
    camera.cx -= kColmapPixelShift;
    camera.cy -= kColmapPixelShift;
    cameras.push_back(camera);
  });
  return cameras;
}

std::vector<SparseImage> ReadImages(const fs::path& path, const std::set<std::uint32_t>& cameras) {
  std::vector<SparseImage> images;
  std::set<std::uint32_t> ids;
  bool expect_points = false;
  internal::ForEachLine(internal::ReadWholeFile(path), [&](std::string_view line, std::int64_t no) {
    if (expect_points) {
      expect_points = false;
      SparseImage& image = images.back();
      if (Trim(line).empty()) return;
      const FieldReader f(line, path, no, ' ');
      if (f.size() % 3 != 0) {
        f.Fail(fmt::format("POINTS2D needs (X, Y, POINT3D_ID) triples, got {} fields", f.size()));
      }
      for (std::size_t k = 0; k < f.size(); k += 3) {
        SparseObservation o;
        o.uv_px =
            Eigen::Vector2d(f.Double(k) - kColmapPixelShift, f.Double(k + 1) - kColmapPixelShift);
        o.point_id = f.Int64(k + 2);
        if (o.point_id < -1) f.Fail(k + 2, fmt::format("point id {}", o.point_id));
        image.observations.push_back(o);
      }
      return;
    }
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, no, ' ');
    if (f.size() != 10) {
      f.Fail(fmt::format(
          "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (10 fields), got {}", f.size()));
    }
    SparseImage image;
    image.id = ReadId(f, 0, "image id");
    if (!ids.insert(image.id).second) f.Fail(0, fmt::format("image {} appears twice", image.id));
    const Eigen::Quaterniond q(f.Double(1), f.Double(2), f.Double(3), f.Double(4));
    const SO3d R_cam_world = internal::RotationFromQuaternion(q, path, no);
    image.T_cam_world = SE3d(R_cam_world, Eigen::Vector3d(f.Double(5), f.Double(6), f.Double(7)));
    image.camera_id = ReadId(f, 8, "camera id");
    if (!cameras.contains(image.camera_id)) {
      f.Fail(8, fmt::format("camera {} is not in cameras.txt", image.camera_id));
    }
    image.name = f.String(9);
    image.registered = true;
    images.push_back(std::move(image));
    expect_points = true;
  });
  return images;
}

std::vector<SparsePoint> ReadPoints(const fs::path& path, std::vector<SparseImage>& images) {
  std::map<std::uint32_t, SparseImage*> by_id;
  for (SparseImage& image : images) by_id[image.id] = &image;
  std::vector<SparsePoint> points;
  std::set<std::int64_t> ids;
  internal::ForEachLine(internal::ReadWholeFile(path), [&](std::string_view line, std::int64_t no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, no, ' ');
    if (f.size() < 8 || (f.size() - 8) % 2 != 0) {
      f.Fail("expected POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID, POINT2D_IDX) pairs");
    }
    SparsePoint point;
    point.id = f.Int64(0);
    if (point.id < 0) f.Fail(0, fmt::format("point id {}", point.id));
    if (!ids.insert(point.id).second) f.Fail(0, fmt::format("point {} appears twice", point.id));
    point.point_world = f.Vector3(1);
    for (int c = 0; c < 3; ++c) {
      const std::int64_t v = f.Int64(4 + c);
      if (v < 0 || v > 255) f.Fail(4 + c, fmt::format("colour {} is outside 0..255", v));
      point.rgb[c] = static_cast<std::uint8_t>(v);
    }
    point.error_px = f.Double(7);
    for (std::size_t k = 8; k < f.size(); k += 2) {
      const std::uint32_t image_id = ReadId(f, k, "image id");
      const std::int64_t index = f.Int64(k + 1);
      const auto it = by_id.find(image_id);
      if (it == by_id.end()) f.Fail(k, fmt::format("image {} is not in images.txt", image_id));
      if (index < 0 || index >= static_cast<std::int64_t>(it->second->observations.size())) {
        f.Fail(k + 1, fmt::format("image {} has no 2D point {} ({} points)", image_id, index,
                                  it->second->observations.size()));
      }
      const std::int64_t listed = it->second->observations[index].point_id;
      if (listed != point.id) {
        f.Fail(k + 1, fmt::format("2D point {} of image {} refers to 3D point {}, not {}", index,
                                  image_id, listed, point.id));
      }
      point.track.push_back({image_id, static_cast<std::uint32_t>(index)});
    }
    points.push_back(std::move(point));
  });
  // A 2D point that names a 3D point must be in that point's track (COLMAP keeps both sides).
  for (const SparseImage& image : images) {
    for (const SparseObservation& o : image.observations) {
      if (o.point_id >= 0 && !ids.contains(o.point_id)) {
        throw InputError(path.parent_path() / "images.txt", 0,
                         fmt::format("image {} ({}) refers to 3D point {}, which is not in "
                                     "points3D.txt",
                                     image.id, image.name, o.point_id));
      }
    }
  }
  return points;
}

}  // namespace

SparseModel ReadColmapTextModel(const fs::path& folder) {
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    if (!fs::is_regular_file(folder / name)) {
      throw InputError(folder / name, 0,
                       "missing: a COLMAP text model has cameras.txt, "
                       "images.txt and points3D.txt");
    }
  }
  SparseModel model;
  model.cameras = ReadCameras(folder / "cameras.txt");
  std::set<std::uint32_t> camera_ids;
  for (const SparseCamera& c : model.cameras) camera_ids.insert(c.id);
  model.images = ReadImages(folder / "images.txt", camera_ids);
  model.points = ReadPoints(folder / "points3D.txt", model.images);
  return model;
}

void WriteColmapTextModel(const fs::path& folder, const SparseModel& model) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder, 0, "cannot create folder: " + ec.message());
  std::string cameras =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  cameras += fmt::format("# Number of cameras: {}\n", model.cameras.size());
  for (const SparseCamera& c : model.cameras) {
    const double cx = c.cx + kColmapPixelShift, cy = c.cy + kColmapPixelShift;
    if (c.radtan.isZero()) {
      cameras += fmt::format("{} PINHOLE {} {} {} {} {} {}\n", c.id, c.width, c.height, c.fx, c.fy,
                             cx, cy);
    } else {
      cameras +=
          fmt::format("{} OPENCV {} {} {} {} {} {} {} {} {} {}\n", c.id, c.width, c.height, c.fx,
                      c.fy, cx, cy, c.radtan[0], c.radtan[1], c.radtan[2], c.radtan[3]);
    }
  }
  std::size_t num_registered = 0, num_observations = 0;
  for (const SparseImage& image : model.images) {
    if (!image.registered) continue;
    ++num_registered;
    for (const SparseObservation& o : image.observations) num_observations += o.point_id >= 0;
  }
  std::string images =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  images +=
      fmt::format("# Number of images: {}, mean observations per image: {}\n", num_registered,
                  num_registered ? static_cast<double>(num_observations) / num_registered : 0.0);
  std::set<std::uint32_t> registered;
  for (const SparseImage& image : model.images) {
    if (!image.registered) continue;
    MAVIS_CHECK(image.name.find_first_of(" \t\n") == std::string::npos,
                "image name '{}' has white space", image.name);
    registered.insert(image.id);
    const Eigen::Quaterniond& q = image.T_cam_world.rotation().quaternion();
    const Eigen::Vector3d& t = image.T_cam_world.translation();
    images += fmt::format("{} {} {} {} {} {} {} {} {} {}\n", image.id, q.w(), q.x(), q.y(), q.z(),
                          t.x(), t.y(), t.z(), image.camera_id, image.name);
    std::string line;
    for (const SparseObservation& o : image.observations) {
      if (!line.empty()) line += ' ';
      line += fmt::format("{} {} {}", o.uv_px.x() + kColmapPixelShift,
                          o.uv_px.y() + kColmapPixelShift, o.point_id);
    }
    images += line + '\n';
  }
  std::size_t track_elements = 0;
  for (const SparsePoint& p : model.points) track_elements += p.track.size();
  std::string points =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  points += fmt::format(
      "# Number of points: {}, mean track length: {}\n", model.points.size(),
      model.points.empty() ? 0.0 : static_cast<double>(track_elements) / model.points.size());
  for (const SparsePoint& p : model.points) {
    std::string line =
        fmt::format("{} {} {} {} {} {} {} {}", p.id, p.point_world.x(), p.point_world.y(),
                    p.point_world.z(), int{p.rgb[0]}, int{p.rgb[1]}, int{p.rgb[2]}, p.error_px);
    for (const TrackElement& e : p.track) {
      MAVIS_CHECK(registered.contains(e.image_id), "point {} observed by unregistered image {}",
                  p.id, e.image_id);
      line += fmt::format(" {} {}", e.image_id, e.observation_index);
    }
    points += line + '\n';
  }
  internal::WriteWholeFile(folder / "cameras.txt", cameras);
  internal::WriteWholeFile(folder / "images.txt", images);
  internal::WriteWholeFile(folder / "points3D.txt", points);
}

PointCloud SparsePointCloud(const SparseModel& model) {
  PointCloud cloud;
  PointField error{.name = "error_px", .values = {}};
  for (const SparsePoint& p : model.points) {
    cloud.points.push_back(p.point_world);
    cloud.colors.push_back(p.rgb);
    error.values.push_back(static_cast<float>(p.error_px));
  }
  cloud.fields.push_back(std::move(error));
  return cloud;
}

void WriteSparsePly(const fs::path& path, const SparseModel& model) {
  WritePly(path, SparsePointCloud(model));
}

}  // namespace mavis::io
