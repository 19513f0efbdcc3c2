#include "mavis/slam/map_io.h"

#include <array>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <type_traits>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::slam {
namespace {

constexpr std::array<char, 8> kMagic = {'M', 'A', 'V', 'I', 'S', 'M', 'A', 'P'};
constexpr std::array<char, 8> kEnd = {'M', 'A', 'P', 'E', 'N', 'D', '!', '!'};
constexpr std::uint64_t kMaxCount = 50'000'000;

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void Bytes(const void* data, size_t n) { out_.write(static_cast<const char*>(data), n); }
  void Vec(const Eigen::Vector2d& v) { Put(v.x()), Put(v.y()); }
  void Vec(const Eigen::Vector3d& v) { Put(v.x()), Put(v.y()), Put(v.z()); }
  void Pose(const SE3d& T) {
    const Eigen::Quaterniond& q = T.rotation().quaternion();
    Put(q.x()), Put(q.y()), Put(q.z()), Put(q.w());
    Vec(T.translation());
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  Reader(std::istream& in, const std::string& name) : in_(in), name_(name) {}
  void SetContext(std::string context) { context_ = std::move(context); }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(name_, 0, context_.empty() ? what : fmt::format("{} ({})", what, context_));
  }
  template <typename T>
  T Get(const char* what) {
    T v;
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) Fail(fmt::format("truncated: stream ends in {}", what));
    return v;
  }
  void Bytes(void* data, size_t n, const char* what) {
    in_.read(static_cast<char*>(data), static_cast<std::streamsize>(n));
    if (!in_) Fail(fmt::format("truncated: stream ends in {}", what));
  }
  std::uint64_t Count(const char* what, std::uint64_t max = kMaxCount) {
    const auto n = Get<std::uint64_t>(what);
    if (n > max) Fail(fmt::format("{} = {} is beyond the bound {}: corrupt data", what, n, max));
    return n;
  }
  double Finite(const char* what) {
    const double v = Get<double>(what);
    if (!std::isfinite(v)) Fail(fmt::format("non-finite {}", what));
    return v;
  }
  Eigen::Vector2d Vec2(const char* what) {
    const double x = Finite(what);
    return {x, Finite(what)};
  }
  Eigen::Vector3d Vec3(const char* what) {
    const double x = Finite(what);
    const double y = Finite(what);
    return {x, y, Finite(what)};
  }
  SE3d Pose(const char* what) {
    const double x = Finite(what), y = Finite(what), z = Finite(what), w = Finite(what);
    Eigen::Quaterniond q(w, x, y, z);
    if (std::abs(q.norm() - 1.0) > 1e-6) Fail(fmt::format("{}: quaternion not unit", what));
    return SE3d(q, Vec3(what));
  }

 private:
  std::istream& in_;
  std::string name_;
  std::string context_;
};

}  // namespace

void WriteMap(const Map& map, const MapFileHeader& header, std::ostream& out) {
  Writer w(out);
  w.Bytes(kMagic.data(), kMagic.size());
  w.Put(kMapFormatVersion);
  w.Put(static_cast<std::int32_t>(header.camera_width));
  w.Put(static_cast<std::int32_t>(header.camera_height));
  w.Put(static_cast<std::uint64_t>(map.next_keyframe_id));
  w.Put(static_cast<std::uint64_t>(map.next_point_id));
  w.Put(static_cast<std::uint64_t>(map.keyframes.size()));
  for (const auto& [id, kf] : map.keyframes) {
    w.Put(static_cast<std::uint64_t>(id));
    w.Put(static_cast<std::int64_t>(kf.t_ns));
    w.Pose(kf.T_map_cam);
    w.Put(static_cast<std::uint64_t>(kf.observations.size()));
    for (const KeyframeObservation& o : kf.observations) {
      w.Vec(o.uv_px);
      w.Vec(o.xn);
      w.Put(static_cast<std::uint64_t>(o.track_id));
      w.Put(static_cast<std::uint64_t>(o.point_id));
      w.Put(o.grey);
    }
    const cv::Mat& th = kf.thumbnail;
    const bool thumb_ok = !th.empty() && th.type() == CV_32F && th.isContinuous();
    w.Put(static_cast<std::int32_t>(thumb_ok ? th.rows : 0));
    w.Put(static_cast<std::int32_t>(thumb_ok ? th.cols : 0));
    if (thumb_ok) w.Bytes(th.data, th.total() * sizeof(float));
    const cv::Mat& d = kf.descriptors;
    const bool desc_ok = !d.empty() && d.type() == CV_8U && d.isContinuous() &&
                         d.rows == static_cast<int>(kf.descriptor_index.size());
    w.Put(static_cast<std::int32_t>(desc_ok ? d.rows : 0));
    w.Put(static_cast<std::int32_t>(desc_ok ? d.cols : 0));
    if (desc_ok) {
      w.Bytes(d.data, d.total());
      for (int i : kf.descriptor_index) w.Put(static_cast<std::int32_t>(i));
    }
  }
  w.Put(static_cast<std::uint64_t>(map.points.size()));
  for (const auto& [id, p] : map.points) {
    w.Put(static_cast<std::uint64_t>(id));
    w.Vec(p.point_map);
    for (int i = 0; i < 9; ++i) w.Put(p.covariance.data()[i]);
    w.Put(static_cast<std::int64_t>(p.first_seen_ns));
    w.Put(p.grey);
    w.Put(static_cast<std::int32_t>(p.num_good_frames));
    w.Put(static_cast<std::int32_t>(p.num_outlier_frames));
    w.Put(static_cast<std::uint8_t>(p.state));
    w.Put(static_cast<std::uint64_t>(p.observations.size()));
    for (const MapPointObservation& o : p.observations) {
      w.Put(static_cast<std::uint64_t>(o.keyframe_id));
      w.Put(static_cast<std::int32_t>(o.index));
    }
  }
  w.Bytes(kEnd.data(), kEnd.size());
}

MapFileHeader ReadMap(std::istream& in, const std::string& name, Map* map) {
  Reader r(in, name);
  std::array<char, 8> magic{};
  r.Bytes(magic.data(), magic.size(), "the magic");
  if (magic != kMagic) r.Fail("not a mavis slam map (wrong magic bytes)");
  const auto version = r.Get<std::uint32_t>("the version");
  if (version != kMapFormatVersion) {
    r.Fail(fmt::format("map format version {}, this build reads version {}", version,
                       kMapFormatVersion));
  }
  MapFileHeader header;
  header.camera_width = r.Get<std::int32_t>("the camera width");
  header.camera_height = r.Get<std::int32_t>("the camera height");
  if (header.camera_width <= 0 || header.camera_height <= 0 || header.camera_width > 100000 ||
      header.camera_height > 100000) {
    r.Fail(
        fmt::format("camera size {}x{} is not valid", header.camera_width, header.camera_height));
  }
  Map m;
  m.next_keyframe_id = r.Get<std::uint64_t>("the keyframe id counter");
  m.next_point_id = r.Get<std::uint64_t>("the point id counter");
  const std::uint64_t num_keyframes = r.Count("the keyframe count", 10'000'000);
  for (std::uint64_t k = 0; k < num_keyframes; ++k) {
    r.SetContext(fmt::format("keyframe {} of {}", k + 1, num_keyframes));
    Keyframe kf;
    kf.id = r.Get<std::uint64_t>("the keyframe id");
    if (kf.id == kInvalidKeyframeId || kf.id >= m.next_keyframe_id || m.keyframes.count(kf.id)) {
      r.Fail(fmt::format("keyframe id {} is invalid or repeated", kf.id));
    }
    kf.t_ns = r.Get<std::int64_t>("the keyframe time");
    kf.T_map_cam = r.Pose("the keyframe pose");
    const std::uint64_t num_obs = r.Count("the observation count", 1'000'000);
    kf.observations.resize(num_obs);
    for (KeyframeObservation& o : kf.observations) {
      o.uv_px = r.Vec2("an observation pixel");
      o.xn = r.Vec2("an observation ray");
      o.track_id = r.Get<std::uint64_t>("an observation track id");
      o.point_id = r.Get<std::uint64_t>("an observation point id");
      o.grey = r.Get<std::uint8_t>("an observation grey value");
    }
    const auto th_rows = r.Get<std::int32_t>("the thumbnail size");
    const auto th_cols = r.Get<std::int32_t>("the thumbnail size");
    if (th_rows < 0 || th_cols < 0 || th_rows > 4096 || th_cols > 4096) {
      r.Fail(fmt::format("thumbnail size {}x{} is not valid", th_cols, th_rows));
    }
    if (th_rows > 0 && th_cols > 0) {
      kf.thumbnail.create(th_rows, th_cols, CV_32F);
      r.Bytes(kf.thumbnail.data, kf.thumbnail.total() * sizeof(float), "the thumbnail");
    }
    const auto d_rows = r.Get<std::int32_t>("the descriptor count");
    const auto d_cols = r.Get<std::int32_t>("the descriptor size");
    if (d_rows < 0 || d_rows > static_cast<std::int64_t>(num_obs) || d_cols < 0 || d_cols > 256) {
      r.Fail(fmt::format("descriptor block {}x{} is not valid", d_rows, d_cols));
    }
    if (d_rows > 0 && d_cols > 0) {
      kf.descriptors.create(d_rows, d_cols, CV_8U);
      r.Bytes(kf.descriptors.data, kf.descriptors.total(), "the descriptors");
      kf.descriptor_index.resize(d_rows);
      for (int& i : kf.descriptor_index) {
        i = r.Get<std::int32_t>("the descriptor index");
        if (i < 0 || i >= static_cast<int>(num_obs)) {
          r.Fail(fmt::format("descriptor index {} outside the {} observations", i, num_obs));
        }
      }
    }
    kf.IndexTracks();
    m.keyframes.emplace(kf.id, std::move(kf));
  }
  const std::uint64_t num_points = r.Count("the point count");
  for (std::uint64_t k = 0; k < num_points; ++k) {
    r.SetContext(fmt::format("point {} of {}", k + 1, num_points));
    MapPoint p;
    p.id = r.Get<std::uint64_t>("the point id");
    if (p.id == kInvalidMapPointId || p.id >= m.next_point_id || m.points.count(p.id)) {
      r.Fail(fmt::format("point id {} is invalid or repeated", p.id));
    }
    p.point_map = r.Vec3("the point position");
    for (int i = 0; i < 9; ++i) p.covariance.data()[i] = r.Finite("the point covariance");
    p.first_seen_ns = r.Get<std::int64_t>("the point time");
    p.grey = r.Get<std::uint8_t>("the point grey value");
    p.num_good_frames = r.Get<std::int32_t>("the point counters");
    p.num_outlier_frames = r.Get<std::int32_t>("the point counters");
    const auto state = r.Get<std::uint8_t>("the point state");
    if (state > 1) r.Fail(fmt::format("point state {} is not valid", state));
    p.state = static_cast<MapPointState>(state);
    const std::uint64_t num_obs = r.Count("the point observation count", 1'000'000);
    p.observations.resize(num_obs);
    for (MapPointObservation& o : p.observations) {
      o.keyframe_id = r.Get<std::uint64_t>("a point observation");
      o.index = r.Get<std::int32_t>("a point observation");
      const Keyframe* kf = m.FindKeyframe(o.keyframe_id);
      if (kf == nullptr || o.index < 0 || o.index >= static_cast<int>(kf->observations.size()) ||
          kf->observations[o.index].point_id != p.id) {
        r.Fail(
            fmt::format("point {} refers to keyframe {} observation {}, which does not "
                        "refer back",
                        p.id, o.keyframe_id, o.index));
      }
    }
    m.points.emplace(p.id, std::move(p));
  }
  r.SetContext("");
  for (const auto& [id, kf] : m.keyframes) {
    for (const KeyframeObservation& o : kf.observations) {
      if (o.point_id != kInvalidMapPointId && m.FindPoint(o.point_id) == nullptr) {
        r.Fail(
            fmt::format("keyframe {} refers to point {}, which is not in the map", id, o.point_id));
      }
    }
  }
  std::array<char, 8> end{};
  r.Bytes(end.data(), end.size(), "the end marker");
  if (end != kEnd) r.Fail("the end marker is missing: corrupt data");
  *map = std::move(m);
  return header;
}

}  // namespace mavis::slam
