// DroneEkf: the delay compensation (drone_ekf.h, "Delays"): the checks every measurement
// passes, plans A (apply on arrival), B (roll back and replay) and C (update at frame time,
// dead-reckon to now), the latency statistics and the history they size.

#include "mavis/fusion/drone_ekf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/fusion/internal/drone_ekf_updates.h"

namespace mavis::fusion {

using internal::FiniteSigma;

namespace {

EkfUpdateResult Fail(FilterStatus status, std::string reason) {
  EkfUpdateResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

DroneEstimate EstimateOf(const DroneEkf::Core& c, bool scale_known) {
  DroneEstimate e;
  e.t_ns = c.t_ns;
  e.x = c.x;
  e.P = c.P;
  e.scale_known = scale_known;
  e.map_attached = c.map_attached;
  e.floor_offset_m = c.floor_offset_m;
  e.R_w0_map = c.R_w0_map;
  return e;
}

}  // namespace

void DroneEkf::Replay(Core& c, const Event& e) const {
  PredictTo(c, e.t_ns);
  const double inf = std::numeric_limits<double>::infinity();
  if (e.accepted[0]) internal::UpdateVelocity(c, e.obs, inf);
  if (e.accepted[1]) internal::UpdateAttitude(c, e.obs, gates_, false);
  c.floor_offset_m = e.floor_offset_after;
  if (e.accepted[2]) internal::UpdateHeight(c, e.obs.height_m, e.obs.height_sigma, inf);
  if (e.accepted[3]) {
    if (!c.map_attached) {
      internal::AttachMapAndUpdate(c, e.obs, options_.slam_map_gravity_aligned,
                                   anchor_ ? &*anchor_ : nullptr);
    } else {
      internal::UpdateSlam(c, e.obs, inf);
    }
  }
}

double DroneEkf::history_window_s() const {
  double max_latency = 0.0;
  for (const LatencyStats& s : latency_) max_latency = std::max(max_latency, s.max_s);
  return std::clamp(1.5 * max_latency + 2.0 * options_.max_step_s, options_.min_history_s,
                    options_.max_history_s);
}

void DroneEkf::RecordLatency(SensorKind kind, double latency_s) {
  LatencyStats& s = latency_[static_cast<std::size_t>(kind)];
  ++s.count;
  s.mean_s += (latency_s - s.mean_s) / s.count;
  s.max_s = std::max(s.max_s, latency_s);
  s.last_s = latency_s;
}

Timestamp DroneEkf::OldestStateTime() const {
  return options_.plan == DelayPlan::kReplay ? base_.t_ns : core_.t_ns;
}

void DroneEkf::PruneHistory(Timestamp now_ns) {
  const Timestamp window_ns = FromSeconds(history_window_s());
  while (!history_.empty() && history_.front().t_ns < now_ns - window_ns) {
    base_ = history_.front().after;
    history_.pop_front();
  }
}

void DroneEkf::FoldCacheUpTo(Timestamp t_ns, bool inclusive) {
  while (!cache_.empty() &&
         (cache_.front().t_ns < t_ns || (inclusive && cache_.front().t_ns == t_ns))) {
    PredictTo(core_, cache_.front().t_ns);
    ApplyFirst(core_, cache_.front().obs, nullptr);
    cache_.pop_front();
  }
}

EkfUpdateResult DroneEkf::Process(Timestamp t_ns, Timestamp arrival_ns, Observation obs) {
  if (!initialised_) return Fail(FilterStatus::kNotInitialised, "filter not initialised");
  const bool finite = obs.v_heading.allFinite() && obs.rpy.allFinite() &&
                      std::isfinite(obs.height_m) && obs.T_map_body.translation().allFinite() &&
                      obs.T_map_body.rotation().quaternion().coeffs().allFinite() &&
                      (!obs.has_velocity || FiniteSigma(obs.velocity_sigma)) &&
                      (!obs.has_attitude || FiniteSigma(obs.roll_pitch_sigma)) &&
                      (!obs.has_attitude || !obs.has_yaw || FiniteSigma(obs.yaw_sigma)) &&
                      (!obs.has_height || FiniteSigma(obs.height_sigma)) &&
                      (!obs.has_slam || (FiniteSigma(obs.slam_position_sigma_m) &&
                                         FiniteSigma(obs.slam_attitude_sigma)));
  if (!finite) return Fail(FilterStatus::kInvalidInput, "non-finite value or sigma <= 0");
  if (arrival_ns < t_ns) {
    return Fail(FilterStatus::kInvalidInput,
                fmt::format("measured at {} s, after its arrival at {} s", FormatSeconds(t_ns),
                            FormatSeconds(arrival_ns)));
  }
  if (has_arrival_ && arrival_ns < last_arrival_ns_) {
    return Fail(FilterStatus::kOutOfOrder,
                fmt::format("arrival at {} s is before the previous one at {} s (time going "
                            "backwards)",
                            FormatSeconds(arrival_ns), FormatSeconds(last_arrival_ns_)));
  }
  if (obs.has_slam && !scale_known_) {
    return Fail(FilterStatus::kNotInitialised,
                "SLAM pose before the map scale is known (InitialiseScale)");
  }
  // The stamps are valid from here on: the latency counts even if the measurement is too old,
  // so the history grows to the stream's latency.
  has_arrival_ = true;
  last_arrival_ns_ = arrival_ns;
  const double latency_s = ToSeconds(arrival_ns - t_ns);
  RecordLatency(obs.kind, latency_s);
  if (t_ns < core_.t_ns && options_.plan != DelayPlan::kReplay) {
    // Plans A and C cannot go back past the state they hold.
    if (options_.plan == DelayPlan::kFrameThenDeadReckon || arrival_ns < core_.t_ns) {
      return Fail(FilterStatus::kTooOld,
                  fmt::format("measurement at {} s is before the filter state at {} s",
                              FormatSeconds(t_ns), FormatSeconds(core_.t_ns)));
    }
  }
  if (options_.plan == DelayPlan::kReplay && t_ns < base_.t_ns) {
    return Fail(FilterStatus::kTooOld,
                fmt::format("measurement at {} s is {:.3f} s late, history covers {:.3f} s",
                            FormatSeconds(t_ns), ToSeconds(arrival_ns - t_ns),
                            ToSeconds(arrival_ns - base_.t_ns)));
  }

  EkfUpdateResult r;
  switch (options_.plan) {
    case DelayPlan::kApplyOnArrival: {
      PredictTo(core_, arrival_ns);
      r = ApplyFirst(core_, obs, nullptr);
      break;
    }
    case DelayPlan::kReplay: {
      const auto later = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                          [](Timestamp t, const Event& e) { return t < e.t_ns; });
      const auto index = static_cast<std::size_t>(later - history_.begin());
      Core c = index == 0 ? base_ : history_[index - 1].after;
      if (index == history_.size()) c = core_;
      PredictTo(c, t_ns);
      Event e;
      e.t_ns = t_ns;
      e.obs = obs;
      r = ApplyFirst(c, obs, &e);
      if (std::none_of(e.accepted.begin(), e.accepted.end(), [](bool a) { return a; })) break;
      e.after = c;
      auto it = history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(index), e) + 1;
      for (; it != history_.end(); ++it) {
        Replay(c, *it);
        it->after = c;
      }
      core_ = c;
      PruneHistory(arrival_ns);
      break;
    }
    case DelayPlan::kFrameThenDeadReckon: {
      if (obs.has_slam) {
        FoldCacheUpTo(t_ns, /*inclusive=*/true);
        PredictTo(core_, t_ns);
        r = ApplyFirst(core_, obs, nullptr);
      } else {
        Event e;
        e.t_ns = t_ns;
        e.obs = obs;
        const auto later = std::upper_bound(cache_.begin(), cache_.end(), t_ns,
                                            [](Timestamp t, const Event& x) { return t < x.t_ns; });
        cache_.insert(later, e);
        r.status = FilterStatus::kAccepted;
        r.deferred = true;
        // Without frames the vision state still follows, one history window behind.
        FoldCacheUpTo(arrival_ns - FromSeconds(history_window_s()), /*inclusive=*/false);
      }
      break;
    }
  }
  r.latency_s = latency_s;
  PruneInputs(OldestStateTime());
  if (r.floor_step || r.map_attached) spdlog::debug("DroneEkf: {}", r.reason);
  return r;
}

DroneEstimate DroneEkf::Estimate(Timestamp now_ns) const {
  Core c = core_;
  if (options_.plan == DelayPlan::kFrameThenDeadReckon) {
    // Dead reckoning from the vision state: predict through the measurements cached since the
    // frame and apply each of them as an EKF update (velocity, attitude, height, with their
    // gates), so the estimate keeps everything plan B would have used. Floor steps and the
    // gate-run bookkeeping are decided once, when the cache is folded into the vision state;
    // here the floor offset of the vision state holds.
    for (const Event& e : cache_) {
      if (e.t_ns > now_ns) break;
      PredictTo(c, e.t_ns);
      if (e.obs.has_velocity) internal::UpdateVelocity(c, e.obs, gates_[2]);
      if (e.obs.has_attitude) internal::UpdateAttitude(c, e.obs, gates_, true);
      if (e.obs.has_height) {
        internal::UpdateHeight(c, e.obs.height_m, e.obs.height_sigma, gates_[1]);
      }
    }
  }
  PredictTo(c, now_ns);
  return EstimateOf(c, scale_known_);
}

DroneEstimate DroneEkf::State() const { return EstimateOf(core_, scale_known_); }

}  // namespace mavis::fusion
