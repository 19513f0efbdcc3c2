// DroneEkf: the measurements (drone_ekf.h, "Updates"): what each Add* call observes, and its
// first application to a filter copy, which decides the gates, floor steps and the map
// attachment that a replay repeats.

#include "mavis/fusion/drone_ekf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "mavis/fusion/internal/drone_ekf_updates.h"

namespace mavis::fusion {

namespace ix = ekf_index;

namespace {

// Replaces a sigma <= 0 by the default; NaN stays NaN and is rejected by the validation.
double SigmaOr(double sigma, double fallback) {
  return sigma > 0.0 || std::isnan(sigma) ? sigma : fallback;
}

}  // namespace

EkfUpdateResult DroneEkf::ApplyFirst(Core& c, const Observation& o, Event* record) {
  EkfUpdateResult r;
  r.status = FilterStatus::kAccepted;
  const auto merge = [&r](const EkfPartResult& part, const char* what) {
    if (part.status != FilterStatus::kAccepted && r.status == FilterStatus::kAccepted) {
      r.status = part.status;
      r.reason = fmt::format("{}: {} (NIS {:.2f}, {} dof)", what, ToString(part.status), part.nis,
                             part.dof);
    }
  };
  std::array<bool, 4> accepted{};
  if (o.has_velocity) {
    r.velocity = internal::UpdateVelocity(c, o, gates_[2]);
    accepted[0] = r.velocity.status == FilterStatus::kAccepted;
    merge(r.velocity, "velocity");
  }
  if (o.has_attitude) {
    r.attitude = internal::UpdateAttitude(c, o, gates_, true);
    accepted[1] = r.attitude.status == FilterStatus::kAccepted;
    merge(r.attitude, "attitude");
  }
  if (o.has_height) {
    // A jump faster than the vehicle can climb is the floor, not the vehicle.
    if (has_last_height_ && c.t_ns > last_height_ns_) {
      const double dt = ToSeconds(c.t_ns - last_height_ns_);
      const double jump = o.height_m - last_height_m_;
      if (std::abs(jump) >
          options_.max_vertical_speed_mps * dt + 4.0 * std::sqrt(2.0) * o.height_sigma) {
        c.floor_offset_m -= jump;
        r.floor_step = true;
        r.reason = fmt::format("floor step of {:+.3f} m (height jump in {:.3f} s)", -jump, dt);
        rejected_height_innovations_.clear();
      }
    }
    has_last_height_ = true;
    last_height_ns_ = c.t_ns;
    last_height_m_ = o.height_m;
    r.height = internal::UpdateHeight(c, o.height_m, o.height_sigma, gates_[1]);
    if (r.height.status == FilterStatus::kRejectedByGate &&
        options_.floor_step_after_rejections > 0) {
      auto& run = rejected_height_innovations_;
      run.push_back(o.height_m + c.floor_offset_m - c.x(ix::kP + 2));
      const auto n = static_cast<std::size_t>(options_.floor_step_after_rejections);
      if (run.size() > n) run.erase(run.begin());
      const auto [lo, hi] = std::minmax_element(run.begin(), run.end());
      if (run.size() == n && *hi - *lo <= options_.floor_step_consistency_m) {
        const double step = std::accumulate(run.begin(), run.end(), 0.0) / static_cast<double>(n);
        c.floor_offset_m -= step;
        run.clear();
        r.height = internal::UpdateHeight(c, o.height_m, o.height_sigma,
                                          std::numeric_limits<double>::infinity());
        r.floor_step = true;
        r.reason = fmt::format("floor step of {:+.3f} m ({} consistent gated heights)", step, n);
      }
    } else if (r.height.status == FilterStatus::kAccepted) {
      rejected_height_innovations_.clear();
    }
    accepted[2] = r.height.status == FilterStatus::kAccepted;
    merge(r.height, "height");
  }
  if (o.has_slam) {
    if (!c.map_attached) {
      r.slam = internal::AttachMapAndUpdate(c, o, options_.slam_map_gravity_aligned,
                                            anchor_ ? &*anchor_ : nullptr);
      r.map_attached = true;
      if (r.reason.empty()) r.reason = "map frame attached at this pose";
    } else {
      r.slam = internal::UpdateSlam(c, o, gates_[6]);
    }
    accepted[3] = r.slam.status == FilterStatus::kAccepted;
    merge(r.slam, "SLAM pose");
  }
  if (record != nullptr) {
    record->accepted = accepted;
    record->floor_offset_after = c.floor_offset_m;
  }
  return r;
}

EkfUpdateResult DroneEkf::AddNavdata(const NavdataSample& n, Timestamp arrival_ns) {
  Observation o;
  o.kind = SensorKind::kNavdata;
  o.has_velocity = true;
  o.v_heading = n.v_body.head<2>();
  o.velocity_sigma = options_.navdata_velocity_sigma_mps;
  o.has_attitude = true;
  o.has_yaw = options_.use_navdata_yaw;
  o.rpy = n.rpy_rad;
  o.roll_pitch_sigma = options_.attitude_sigma_rad;
  o.yaw_sigma = options_.yaw_sigma_rad;
  o.has_height = true;
  o.height_m = n.altitude_m;
  o.height_sigma = options_.height_sigma_m;
  if (!n.v_body.allFinite()) o.v_heading.setConstant(std::numeric_limits<double>::quiet_NaN());
  return Process(n.t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddVelocity(Timestamp t_ns, Timestamp arrival_ns,
                                      const Eigen::Vector2d& v_heading, double sigma_mps) {
  Observation o;
  o.kind = SensorKind::kVelocity;
  o.has_velocity = true;
  o.v_heading = v_heading;
  o.velocity_sigma = SigmaOr(sigma_mps, options_.navdata_velocity_sigma_mps);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddHeight(Timestamp t_ns, Timestamp arrival_ns, double height_m,
                                    double sigma_m) {
  Observation o;
  o.kind = SensorKind::kHeight;
  o.has_height = true;
  o.height_m = height_m;
  o.height_sigma = SigmaOr(sigma_m, options_.height_sigma_m);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddAttitude(Timestamp t_ns, Timestamp arrival_ns, double roll_rad,
                                      double pitch_rad, double yaw_rad, bool has_yaw,
                                      double sigma_rad) {
  Observation o;
  o.kind = SensorKind::kAttitude;
  o.has_attitude = true;
  o.has_yaw = has_yaw;
  o.rpy = Eigen::Vector3d(roll_rad, pitch_rad, has_yaw ? yaw_rad : 0.0);
  o.roll_pitch_sigma = SigmaOr(sigma_rad, options_.attitude_sigma_rad);
  o.yaw_sigma = SigmaOr(sigma_rad, options_.yaw_sigma_rad);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddSlamPose(const SlamPoseMeasurement& pose) {
  Observation o;
  o.kind = SensorKind::kSlamPose;
  o.has_slam = true;
  o.T_map_body = pose.T_map_body;
  o.slam_position_sigma_m = SigmaOr(pose.position_sigma_m, options_.slam_position_sigma_m);
  o.slam_attitude_sigma = SigmaOr(pose.attitude_sigma_rad, options_.slam_attitude_sigma_rad);
  return Process(pose.t_ns, pose.arrival_ns, o);
}

}  // namespace mavis::fusion
