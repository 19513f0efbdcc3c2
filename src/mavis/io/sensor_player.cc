#include "mavis/io/sensor_player.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/base/errors.h"

namespace mavis::io {

void SensorPlayerOptions::Check() const {
  // 1e9 s keeps first stamp + offset inside int64 nanoseconds.
  MAVIS_CHECK_OPTION_GE(start_offset_s, 0.0);
  MAVIS_CHECK_OPTION_LE(start_offset_s, 1e9);
  if (stop_offset_s) {
    const double stop_offset = *stop_offset_s;
    MAVIS_CHECK_OPTION_GT(stop_offset, start_offset_s);
    MAVIS_CHECK_OPTION_LE(stop_offset, 1e9);
  }
  for (const std::string& name : skip_streams) {
    if (name.empty()) throw InvalidOptions("invalid option: skip_streams holds an empty name");
  }
}

SensorPlayer::SensorPlayer(std::shared_ptr<const EurocDataset> dataset,
                           const SensorPlayerOptions& options)
    : dataset_(std::move(dataset)), options_(options) {
  MAVIS_CHECK(dataset_ != nullptr);
  options_.Check();
  const std::vector<std::string> names = dataset_->StreamNames();
  for (const std::string& skip : options_.skip_streams) {
    if (std::find(names.begin(), names.end(), skip) == names.end()) {
      throw InvalidOptions(fmt::format("invalid option: skip_streams: no stream '{}' (have {})",
                                       skip, fmt::join(names, ", ")));
    }
  }
  auto played = [&](const std::string& name) {
    return std::find(options_.skip_streams.begin(), options_.skip_streams.end(), name) ==
           options_.skip_streams.end();
  };
  for (std::size_t i = 0; i < dataset_->imus.size(); ++i) {
    if (played(dataset_->imus[i].name)) cursors_.push_back({Kind::kImu, i});
  }
  for (std::size_t i = 0; i < dataset_->ground_truths.size(); ++i) {
    if (played(dataset_->ground_truths[i].name)) cursors_.push_back({Kind::kGroundTruth, i});
  }
  for (std::size_t i = 0; i < dataset_->positions.size(); ++i) {
    if (played(dataset_->positions[i].name)) cursors_.push_back({Kind::kPosition, i});
  }
  for (std::size_t i = 0; i < dataset_->ranges.size(); ++i) {
    if (played(dataset_->ranges[i].name)) cursors_.push_back({Kind::kRange, i});
  }
  for (std::size_t i = 0; i < dataset_->altitudes.size(); ++i) {
    if (played(dataset_->altitudes[i].name)) cursors_.push_back({Kind::kAltitude, i});
  }
  for (std::size_t i = 0; i < dataset_->navdata.size(); ++i) {
    if (played(dataset_->navdata[i].name)) cursors_.push_back({Kind::kNavdata, i});
  }
  for (std::size_t i = 0; i < dataset_->cameras.size(); ++i) {
    if (played(dataset_->cameras[i].name)) cursors_.push_back({Kind::kCamera, i});
  }

  bool any = false;
  first_ns_ = std::numeric_limits<Timestamp>::max();
  for (const Cursor& c : cursors_) {
    if (StreamSize(c) > 0) {
      first_ns_ = std::min(first_ns_, StampAt(c, 0));
      any = true;
    }
  }
  if (!any) first_ns_ = 0;
  start_ns_ =
      options_.start_ns ? *options_.start_ns : first_ns_ + FromSeconds(options_.start_offset_s);
  stop_ns_ = options_.stop_ns         ? *options_.stop_ns
             : options_.stop_offset_s ? first_ns_ + FromSeconds(*options_.stop_offset_s)
                                      : std::numeric_limits<Timestamp>::max();
  if (stop_ns_ <= start_ns_) {
    throw InvalidOptions(fmt::format("invalid option: stop {} is not after start {}",
                                     FormatSeconds(stop_ns_), FormatSeconds(start_ns_)));
  }

  // Streams are sorted (the readers enforce strictly increasing stamps): bisect the window.
  for (Cursor& c : cursors_) {
    const std::size_t n = StreamSize(c);
    auto lower_bound = [&](Timestamp t) {
      std::size_t lo = 0;
      std::size_t hi = n;
      while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (StampAt(c, mid) < t) {
          lo = mid + 1;
        } else {
          hi = mid;
        }
      }
      return lo;
    };
    c.next = lower_bound(start_ns_);
    c.end = lower_bound(stop_ns_);
  }
}

std::size_t SensorPlayer::StreamSize(const Cursor& c) const {
  switch (c.kind) {
    case Kind::kImu:
      return dataset_->imus[c.stream].samples.size();
    case Kind::kGroundTruth:
      return dataset_->ground_truths[c.stream].samples.size();
    case Kind::kPosition:
      return dataset_->positions[c.stream].samples.size();
    case Kind::kRange:
      return dataset_->ranges[c.stream].samples.size();
    case Kind::kAltitude:
      return dataset_->altitudes[c.stream].samples.size();
    case Kind::kNavdata:
      return dataset_->navdata[c.stream].samples.size();
    case Kind::kCamera:
      return dataset_->cameras[c.stream].frames.size();
  }
  return 0;
}

Timestamp SensorPlayer::StampAt(const Cursor& c, std::size_t i) const {
  switch (c.kind) {
    case Kind::kImu:
      return dataset_->imus[c.stream].samples[i].t_ns;
    case Kind::kGroundTruth:
      return dataset_->ground_truths[c.stream].samples[i].t_ns;
    case Kind::kPosition:
      return dataset_->positions[c.stream].samples[i].t_ns;
    case Kind::kRange:
      return dataset_->ranges[c.stream].samples[i].t_ns;
    case Kind::kAltitude:
      return dataset_->altitudes[c.stream].samples[i].t_ns;
    case Kind::kNavdata:
      return dataset_->navdata[c.stream].samples[i].t_ns;
    case Kind::kCamera:
      return dataset_->cameras[c.stream].frames[i].t_ns;
  }
  return 0;
}

std::size_t SensorPlayer::NextCursor() const {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  Timestamp best_t = 0;
  // Cursors are in rank order (IMU, ground truth, positions, ranges, altitudes, navdata,
  // cameras), so the first minimum wins ties.
  for (std::size_t k = 0; k < cursors_.size(); ++k) {
    const Cursor& c = cursors_[k];
    if (c.next >= c.end) continue;
    const Timestamp t = StampAt(c, c.next);
    if (best == std::numeric_limits<std::size_t>::max() || t < best_t) {
      best = k;
      best_t = t;
    }
  }
  return best;
}

std::optional<Timestamp> SensorPlayer::PeekTimestamp() const {
  const std::size_t k = NextCursor();
  if (k == std::numeric_limits<std::size_t>::max()) return std::nullopt;
  return StampAt(cursors_[k], cursors_[k].next);
}

std::optional<Measurement> SensorPlayer::Next() {
  const std::size_t k = NextCursor();
  if (k == std::numeric_limits<std::size_t>::max()) return std::nullopt;
  Cursor& c = cursors_[k];
  const std::size_t i = c.next;
  std::optional<Measurement> m;
  switch (c.kind) {
    case Kind::kImu:
      m = dataset_->imus[c.stream].samples[i];
      break;
    case Kind::kGroundTruth:
      m = dataset_->ground_truths[c.stream].samples[i];
      break;
    case Kind::kPosition:
      m = dataset_->positions[c.stream].samples[i];
      break;
    case Kind::kRange:
      m = dataset_->ranges[c.stream].samples[i];
      break;
    case Kind::kAltitude:
      m = dataset_->altitudes[c.stream].samples[i];
      break;
    case Kind::kNavdata:
      m = dataset_->navdata[c.stream].samples[i];
      break;
    case Kind::kCamera: {
      const EurocCameraStream& camera = dataset_->cameras[c.stream];
      ImageFrame frame{
          .t_ns = camera.frames[i].t_ns, .camera_index = camera.camera_index, .image = {}};
      if (options_.load_images) frame.image = camera.LoadImage(i, options_.image_mode);
      m = std::move(frame);
      break;
    }
  }
  // Advance only once the measurement exists: a failed image read can be retried or reported.
  ++c.next;
  ++num_emitted_;
  return m;
}

std::size_t SensorPlayer::num_remaining() const {
  std::size_t n = 0;
  for (const Cursor& c : cursors_) n += c.end - c.next;
  return n;
}

}  // namespace mavis::io
