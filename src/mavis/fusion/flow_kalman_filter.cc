#include "mavis/fusion/flow_kalman_filter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>

#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/fusion/chi_square.h"

namespace mavis::fusion {

namespace {

std::array<double, 3> GatesByDof(double probability) {
  return {ChiSquareQuantile(1, probability), ChiSquareQuantile(2, probability),
          ChiSquareQuantile(3, probability)};
}

FusionResult Status(FilterStatus status, std::string reason) {
  FusionResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

Eigen::Vector3d WorldAcceleration(const Eigen::Vector3d& accel_body, const SO3d& R_world_body,
                                  double gravity_mps2) {
  return R_world_body * accel_body - Eigen::Vector3d(0.0, 0.0, gravity_mps2);
}

void FlowKalmanFilterOptions::Check() const {
  horizontal.Check();
  vertical.Check();
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
  MAVIS_CHECK_OPTION_GE(min_velocity_quality, 0.0);
  MAVIS_CHECK_OPTION_LE(min_velocity_quality, 1.0);
  MAVIS_CHECK_OPTION_GT(velocity_gate_probability, 0.0);
  MAVIS_CHECK_OPTION_LT(velocity_gate_probability, 1.0);
  MAVIS_CHECK_OPTION_GT(position_gate_probability, 0.0);
  MAVIS_CHECK_OPTION_LT(position_gate_probability, 1.0);
  MAVIS_CHECK_OPTION_GT(sonar_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(min_sonar_range_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_sonar_range_m, min_sonar_range_m);
  MAVIS_CHECK_OPTION_GT(max_sonar_tilt_rad, 0.0);
  MAVIS_CHECK_OPTION_LT(max_sonar_tilt_rad, 1.5);
  MAVIS_CHECK_OPTION_GT(height_gate_probability, 0.0);
  MAVIS_CHECK_OPTION_LT(height_gate_probability, 1.0);
  MAVIS_CHECK_OPTION_GE(rebase_after_rejections, 0);
  MAVIS_CHECK_OPTION_GT(rebase_consistency_m, 0.0);
  MAVIS_CHECK_OPTION_GE(max_delay_ns, 0);
  MAVIS_CHECK_OPTION_GE(max_extrapolation_ns, 0);
  MAVIS_CHECK_OPTION_GT(coasting_after_ns, 0);
}

FlowKalmanFilter::FlowKalmanFilter(const FlowKalmanFilterOptions& options)
    : options_(options),
      axes_{AxisKalmanFilter(options.horizontal), AxisKalmanFilter(options.horizontal),
            AxisKalmanFilter(options.vertical)} {
  options_.Check();
  velocity_gates_ = GatesByDof(options_.velocity_gate_probability);
  position_gates_ = GatesByDof(options_.position_gate_probability);
  height_gates_ = GatesByDof(options_.height_gate_probability);
}

void FlowKalmanFilter::Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world,
                                  const Eigen::Vector3d& v_world) {
  MAVIS_CHECK(p_world.allFinite() && v_world.allFinite(), "non-finite initial state");
  for (int i = 0; i < 3; ++i) axes_[i].Reset(p_world(i), v_world(i));
  initialised_ = true;
  t_ns_ = t_ns;
  last_velocity_ns_ = t_ns;
  has_velocity_ = false;
  last_accel_world_.setZero();
  history_.clear();
  base_ = Save();
  base_t_ns_ = t_ns;
  floor_offset_m_ = 0.0;
  rejected_height_innovations_.clear();
}

FusionResult FlowKalmanFilter::Predict(Timestamp t_ns, const Eigen::Vector3d& a_world) {
  if (!initialised_) return Status(FilterStatus::kNotInitialised, "filter not initialised");
  if (!a_world.allFinite()) {
    return Status(FilterStatus::kInvalidInput, "non-finite acceleration");
  }
  if (t_ns == t_ns_) {
    return Status(FilterStatus::kDuplicateTime,
                  fmt::format("input at {} s has the filter's time (dt = 0)", FormatSeconds(t_ns)));
  }
  if (t_ns < t_ns_) {
    return Status(FilterStatus::kOutOfOrder,
                  fmt::format("input at {} s is {:.6f} s before the filter time {} s",
                              FormatSeconds(t_ns), ToSeconds(t_ns_ - t_ns), FormatSeconds(t_ns_)));
  }
  Event e;
  e.t_ns = t_ns;
  e.t_begin_ns = t_ns_;
  e.a_world = a_world;
  Run(e);
  e.after = Save();
  history_.push_back(e);
  t_ns_ = t_ns;
  last_accel_world_ = a_world;
  while (!history_.empty() && history_.front().t_ns <= t_ns_ - options_.max_delay_ns) {
    base_ = history_.front().after;
    base_t_ns_ = history_.front().t_ns;
    history_.pop_front();
  }
  FusionResult r;
  r.status = FilterStatus::kAccepted;
  return r;
}

FusionResult FlowKalmanFilter::PredictImu(const ImuSample& imu, const SO3d& R_world_body) {
  return Predict(imu.t_ns, WorldAcceleration(imu.accel_body, R_world_body, options_.gravity_mps2));
}

FlowKalmanFilter::Snapshot FlowKalmanFilter::Save() const {
  Snapshot s;
  for (int i = 0; i < 3; ++i) s[i] = {axes_[i].state(), axes_[i].covariance()};
  return s;
}

void FlowKalmanFilter::Restore(const Snapshot& snapshot) {
  for (int i = 0; i < 3; ++i) axes_[i].SetState(snapshot[i].x, snapshot[i].P);
}

void FlowKalmanFilter::Run(const Event& e) {
  const AxisKalmanFilter::Row h = e.kind == Kind::kPosition ? AxisKalmanFilter::Row(1.0, 0.0, 0.0)
                                                            : AxisKalmanFilter::Row(0.0, 1.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    if (e.is_prediction) {
      axes_[i].Predict(ToSeconds(e.t_ns - e.t_begin_ns), e.a_world(i));
    } else if (e.measured[i]) {
      axes_[i].Update(h, e.z(i), e.variance(i));
    }
  }
}

FusionResult FlowKalmanFilter::Apply(Timestamp t_ns, Kind kind, const Eigen::Vector3d& z,
                                     const Eigen::Vector3d& variance,
                                     const std::array<bool, 3>& measured,
                                     const std::array<double, 3>& gate_by_dof,
                                     bool apply_when_gated) {
  if (!initialised_) return Status(FilterStatus::kNotInitialised, "filter not initialised");
  int dof = 0;
  for (int i = 0; i < 3; ++i) {
    if (!measured[i]) continue;
    ++dof;
    if (!std::isfinite(z(i)) || !std::isfinite(variance(i)) || !(variance(i) > 0.0)) {
      return Status(FilterStatus::kInvalidInput,
                    fmt::format("axis {}: value {} with variance {} (need finite, variance > 0)",
                                "xyz"[i], z(i), variance(i)));
    }
  }
  MAVIS_CHECK(dof > 0, "measurement of no axis");
  if (t_ns > t_ns_) {
    if (t_ns - t_ns_ > options_.max_extrapolation_ns) {
      return Status(FilterStatus::kTooFarAhead,
                    fmt::format("measurement at {} s is {:.3f} s ahead of the last IMU input",
                                FormatSeconds(t_ns), ToSeconds(t_ns - t_ns_)));
    }
    // The IMU lags a little: carry the state forward with the last acceleration.
    Predict(t_ns, last_accel_world_);
  }
  if (t_ns_ - t_ns > options_.max_delay_ns || t_ns < base_t_ns_) {
    return Status(
        FilterStatus::kTooOld,
        fmt::format("measurement at {} s is {:.3f} s late, history covers {:.3f} s",
                    FormatSeconds(t_ns), ToSeconds(t_ns_ - t_ns), ToSeconds(t_ns_ - base_t_ns_)));
  }

  // Roll back to t_ns: the state after the last event at or before it, then the part of the
  // IMU step that spans t_ns.
  const Snapshot current = Save();
  const auto first_later = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                            [](Timestamp t, const Event& e) { return t < e.t_ns; });
  const auto index = static_cast<std::size_t>(first_later - history_.begin());
  const bool rolled_back = index < history_.size();
  if (rolled_back) Restore(index == 0 ? base_ : history_[index - 1].after);
  std::optional<Event> head;  // the first part of a split IMU step
  if (rolled_back && history_[index].is_prediction && history_[index].t_begin_ns < t_ns) {
    head = history_[index];
    head->t_ns = t_ns;
    Run(*head);
    head->after = Save();
  }

  FusionResult r;
  r.measured = measured;
  r.delay_s = ToSeconds(t_ns_ - t_ns);
  const AxisKalmanFilter::Row h = kind == Kind::kPosition ? AxisKalmanFilter::Row(1.0, 0.0, 0.0)
                                                          : AxisKalmanFilter::Row(0.0, 1.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    if (!measured[i]) continue;
    r.axes[i] = axes_[i].Innovation(h, z(i), variance(i));
    r.nis += r.axes[i].nis;
  }
  const double gate = gate_by_dof[dof - 1];
  if (!(r.nis <= gate) && !apply_when_gated) {
    Restore(current);
    r.status = FilterStatus::kRejectedByGate;
    for (int i = 0; i < 3; ++i) {
      if (measured[i]) r.axes[i].status = FilterStatus::kRejectedByGate;
    }
    r.reason = fmt::format("normalised innovation {:.2f} above the chi-square({}) gate {:.2f}",
                           r.nis, dof, gate);
    return r;
  }
  Event m;
  m.t_ns = t_ns;
  m.is_prediction = false;
  m.kind = kind;
  m.measured = measured;
  m.z = z;
  m.variance = variance;
  for (int i = 0; i < 3; ++i) {
    if (measured[i]) r.axes[i] = axes_[i].Update(h, z(i), variance(i));
  }
  m.after = Save();
  r.status = FilterStatus::kAccepted;

  // Insert (head, measurement) before the later events, then replay those.
  auto it = history_.begin() + static_cast<std::ptrdiff_t>(index);
  if (head) {
    it->t_begin_ns = t_ns;
    it = history_.insert(it, *head) + 1;
  }
  it = history_.insert(it, m) + 1;
  for (; it != history_.end(); ++it) {
    Run(*it);
    it->after = Save();
  }
  return r;
}

FusionResult FlowKalmanFilter::UpdateVelocity(const VelocityMeasurement& m) {
  if (!initialised_) return Status(FilterStatus::kNotInitialised, "filter not initialised");
  if (!std::isfinite(m.quality)) {
    return Status(FilterStatus::kInvalidInput, "non-finite velocity quality");
  }
  if (m.quality < options_.min_velocity_quality) {
    return Status(FilterStatus::kCoasting,
                  fmt::format("velocity quality {:.2f} below {:.2f}: coasting on the IMU",
                              m.quality, options_.min_velocity_quality));
  }
  FusionResult r = Apply(m.t_ns, Kind::kVelocity, m.v_world, m.sigma_mps.cwiseAbs2(),
                         {true, true, !m.horizontal_only}, velocity_gates_);
  if (r.status == FilterStatus::kAccepted) {
    last_velocity_ns_ = std::max(last_velocity_ns_, m.t_ns);
    has_velocity_ = true;
  }
  return r;
}

FusionResult FlowKalmanFilter::UpdatePosition(Timestamp t_ns, const Eigen::Vector3d& p_world,
                                              const Eigen::Vector3d& sigma_m) {
  return Apply(t_ns, Kind::kPosition, p_world, sigma_m.cwiseAbs2(), {true, true, true},
               position_gates_);
}

FusionResult FlowKalmanFilter::UpdateHeight(Timestamp t_ns, double height_m, double sigma_m) {
  const Eigen::Vector3d variance(0.0, 0.0, sigma_m * sigma_m);
  FusionResult r =
      Apply(t_ns, Kind::kPosition, Eigen::Vector3d(0.0, 0.0, height_m + floor_offset_m_), variance,
            {false, false, true}, height_gates_);
  if (r.status == FilterStatus::kAccepted) {
    rejected_height_innovations_.clear();
    return r;
  }
  if (r.status != FilterStatus::kRejectedByGate || options_.rebase_after_rejections == 0) return r;

  // A floor step shows as a run of rejected heights with the same innovation, a spike does not.
  auto& run = rejected_height_innovations_;
  run.push_back(r.axes[2].innovation);
  const auto n = static_cast<std::size_t>(options_.rebase_after_rejections);
  if (run.size() > n) run.erase(run.begin());
  if (run.size() < n) return r;
  const auto [lo, hi] = std::minmax_element(run.begin(), run.end());
  if (*hi - *lo > options_.rebase_consistency_m) return r;
  const double step_m = -std::accumulate(run.begin(), run.end(), 0.0) / static_cast<double>(n);
  floor_offset_m_ += step_m;
  run.clear();
  FusionResult rebased =
      Apply(t_ns, Kind::kPosition, Eigen::Vector3d(0.0, 0.0, height_m + floor_offset_m_), variance,
            {false, false, true}, height_gates_,
            /*apply_when_gated=*/true);
  rebased.rebased = true;
  rebased.reason = fmt::format(
      "floor moved by {:+.3f} m ({} consistent rejected heights): floor "
      "offset now {:.3f} m",
      step_m, n, floor_offset_m_);
  spdlog::debug("FlowKalmanFilter: {}", rebased.reason);
  return rebased;
}

FusionResult FlowKalmanFilter::UpdateSonar(const RangeSample& range, const SO3d& R_world_body) {
  if (!range.valid) return Status(FilterStatus::kInvalidInput, "sonar dropout (no echo)");
  if (!std::isfinite(range.range_m) || range.range_m < options_.min_sonar_range_m ||
      range.range_m > options_.max_sonar_range_m) {
    return Status(FilterStatus::kInvalidInput,
                  fmt::format("sonar range {} m outside [{}, {}] m", range.range_m,
                              options_.min_sonar_range_m, options_.max_sonar_range_m));
  }
  const double cos_tilt = R_world_body.matrix()(2, 2);
  if (!(cos_tilt >= std::cos(options_.max_sonar_tilt_rad))) {
    return Status(FilterStatus::kInvalidInput,
                  fmt::format("tilt {:.1f} deg above the sonar limit {:.1f} deg",
                              std::acos(std::clamp(cos_tilt, -1.0, 1.0)) * 180.0 / std::numbers::pi,
                              options_.max_sonar_tilt_rad * 180.0 / std::numbers::pi));
  }
  return UpdateHeight(range.t_ns, range.range_m * cos_tilt, options_.sonar_sigma_m * cos_tilt);
}

FlowFilterEstimate FlowKalmanFilter::Estimate() const {
  FlowFilterEstimate e;
  e.t_ns = t_ns_;
  for (int i = 0; i < 3; ++i) {
    e.p_world(i) = axes_[i].position();
    e.v_world(i) = axes_[i].velocity();
    e.accel_bias(i) = axes_[i].accel_bias();
    e.position_covariance(i, i) = axes_[i].position_variance();
    e.velocity_covariance(i, i) = axes_[i].velocity_variance();
  }
  e.coasting =
      !initialised_ || !has_velocity_ || t_ns_ - last_velocity_ns_ > options_.coasting_after_ns;
  e.floor_offset_m = floor_offset_m_;
  return e;
}

}  // namespace mavis::fusion
