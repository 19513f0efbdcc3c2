#include "mavis/eval/association.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "mavis/base/errors.h"

namespace mavis::eval {

namespace {

bool IsSortedByTime(const Trajectory& trajectory) {
  return std::is_sorted(trajectory.begin(), trajectory.end(),
                        [](const StampedPose& a, const StampedPose& b) { return a.t_ns < b.t_ns; });
}

// evo compares stamps as float64 seconds, each the double nearest to the decimal in the file.
// Differences in double seconds are what decide exact ties (a 30 Hz stamp exactly between two
// 100 Hz ones: fr2/desk has one), so we compute them the same way rather than in exact ns.
// whole + fraction rounds once, to the double nearest to t_ns * 1e-9.
double EvoSeconds(Timestamp t_ns) {
  return static_cast<double>(t_ns / kNanosecondsPerSecond) +
         static_cast<double>(t_ns % kNanosecondsPerSecond) / 1e9;
}

// Index of the stamp in `sorted_s` closest to t_s, the first one on a tie, which is what numpy's
// argmin over |stamps - t| returns. Rounding is monotonic, so the closest is a neighbour of the
// insertion point.
std::size_t ClosestIndex(const std::vector<double>& sorted_s, double t_s) {
  const auto after = std::lower_bound(sorted_s.begin(), sorted_s.end(), t_s);
  if (after == sorted_s.begin()) return 0;
  auto before = std::prev(after);
  if (after == sorted_s.end() || t_s - *before <= *after - t_s) {
    while (before != sorted_s.begin() && *std::prev(before) == *before) --before;
    return static_cast<std::size_t>(before - sorted_s.begin());
  }
  return static_cast<std::size_t>(after - sorted_s.begin());
}

}  // namespace

void AssociationOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_diff_s, 0.0);
  MAVIS_CHECK_OPTION_LT(max_diff_s, 1e9);  // also rejects NaN and inf
  const double abs_offset_s = std::abs(offset_s);
  MAVIS_CHECK_OPTION_LT(abs_offset_s, 1e9);
}

Association AssociateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                  const AssociationOptions& options) {
  options.Check();
  MAVIS_CHECK(IsSortedByTime(reference), "reference trajectory is not sorted by time");
  MAVIS_CHECK(IsSortedByTime(estimate), "estimate trajectory is not sorted by time");

  Association association;
  if (reference.empty() || estimate.empty()) return association;

  // evo lets the shorter trajectory drive; on equal counts the estimate ("second") drives. It
  // shifts the stamps of the longer one: by +offset if that is the estimate, else by -offset.
  association.reference_drives = reference.size() < estimate.size();
  const Trajectory& driving = association.reference_drives ? reference : estimate;
  const Trajectory& other = association.reference_drives ? estimate : reference;
  const double shift_s = association.reference_drives ? options.offset_s : -options.offset_s;
  std::vector<double> other_s(other.size());
  for (std::size_t j = 0; j < other.size(); ++j) other_s[j] = EvoSeconds(other[j].t_ns) + shift_s;

  std::size_t previous_partner = std::numeric_limits<std::size_t>::max();
  for (std::size_t i = 0; i < driving.size(); ++i) {
    const double t_s = EvoSeconds(driving[i].t_ns);
    const std::size_t j = ClosestIndex(other_s, t_s);
    if (!(std::abs(other_s[j] - t_s) <= options.max_diff_s)) continue;
    if (j == previous_partner) ++association.num_shared_partners;
    previous_partner = j;
    association.reference_indices.push_back(association.reference_drives ? i : j);
    association.estimate_indices.push_back(association.reference_drives ? j : i);
  }
  return association;
}

Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<std::size_t>& indices) {
  Trajectory selected;
  selected.reserve(indices.size());
  for (const std::size_t i : indices) {
    MAVIS_CHECK(i < trajectory.size(), "pose index {} of {}", i, trajectory.size());
    selected.push_back(trajectory[i]);
  }
  return selected;
}

}  // namespace mavis::eval
