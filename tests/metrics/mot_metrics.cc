#include "tests/metrics/mot_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "engine/geometry/assignment.h"

namespace skywatch::metrics {
namespace {

void CheckUniqueIds(const std::vector<MotObject>& objects, const char* what) {
  std::set<std::int64_t> ids;
  for (const auto& o : objects)
    if (!ids.insert(o.id).second)
      throw std::invalid_argument(std::string("duplicate ") + what + " id " + std::to_string(o.id) +
                                  " in one frame");
}

// Indices of the hypotheses that the joint matching to truth + don't care
// gives to a don't-care object.
std::vector<int> DontCareMatches(const MotFrame& frame, double threshold_m) {
  std::vector<int> out;
  if (frame.dont_care.empty() || frame.hypotheses.empty()) return out;
  const int n = static_cast<int>(frame.truth.size());
  const int k = static_cast<int>(frame.dont_care.size());
  const int m = static_cast<int>(frame.hypotheses.size());
  Eigen::MatrixXd cost(n + k, m);
  for (int i = 0; i < n + k; ++i) {
    const Eigen::Vector3d& p = i < n ? frame.truth[i].position : frame.dont_care[i - n].position;
    for (int j = 0; j < m; ++j) {
      const double d = (p - frame.hypotheses[j].position).norm();
      cost(i, j) = d < threshold_m ? d : std::numeric_limits<double>::infinity();
    }
  }
  const AssignmentResult assignment = SolveAssignment(cost);
  for (int i = n; i < n + k; ++i)
    if (assignment.row_to_col[i] >= 0) out.push_back(assignment.row_to_col[i]);
  return out;
}

}  // namespace

std::vector<MotFrame> WithoutDontCare(const std::vector<MotFrame>& frames, double threshold_m) {
  std::vector<MotFrame> out;
  out.reserve(frames.size());
  for (const MotFrame& frame : frames) {
    MotFrame f;
    f.truth = frame.truth;
    std::vector<int> drop = DontCareMatches(frame, threshold_m);
    std::sort(drop.begin(), drop.end());
    for (int j = 0; j < static_cast<int>(frame.hypotheses.size()); ++j)
      if (!std::binary_search(drop.begin(), drop.end(), j))
        f.hypotheses.push_back(frame.hypotheses[j]);
    out.push_back(std::move(f));
  }
  return out;
}

std::int64_t CountDontCareHypotheses(const std::vector<MotFrame>& frames, double threshold_m) {
  std::int64_t count = 0;
  for (const MotFrame& frame : frames)
    count += static_cast<std::int64_t>(DontCareMatches(frame, threshold_m).size());
  return count;
}

double Rmse(const std::vector<double>& errors) {
  if (errors.empty()) return 0.0;
  double sum = 0.0;
  for (double e : errors) sum += e * e;
  return std::sqrt(sum / errors.size());
}

ClearMotResult ComputeClearMot(const std::vector<MotFrame>& input, double threshold_m) {
  const std::vector<MotFrame> frames = WithoutDontCare(input, threshold_m);
  ClearMotResult r;
  std::map<std::int64_t, std::int64_t> previous;    // truth -> hypothesis, last frame
  std::map<std::int64_t, std::int64_t> last_match;  // truth -> last hypothesis ever
  double sum_distance = 0.0, sum_squared = 0.0;
  for (const MotFrame& frame : frames) {
    CheckUniqueIds(frame.truth, "truth");
    CheckUniqueIds(frame.hypotheses, "hypothesis");
    const int n = static_cast<int>(frame.truth.size());
    const int m = static_cast<int>(frame.hypotheses.size());
    r.num_truth += n;
    r.num_hypotheses += m;
    std::vector<int> truth_to_hyp(n, -1), hyp_to_truth(m, -1);
    auto distance = [&](int i, int j) {
      return (frame.truth[i].position - frame.hypotheses[j].position).norm();
    };
    // 1. Keep last frame's correspondences that are still valid.
    for (int i = 0; i < n; ++i) {
      const auto it = previous.find(frame.truth[i].id);
      if (it == previous.end()) continue;
      for (int j = 0; j < m; ++j)
        if (frame.hypotheses[j].id == it->second && hyp_to_truth[j] < 0 &&
            distance(i, j) < threshold_m) {
          truth_to_hyp[i] = j;
          hyp_to_truth[j] = i;
        }
    }
    // 2. Minimum-distance matching of the rest within the threshold.
    std::vector<int> rows, cols;
    for (int i = 0; i < n; ++i)
      if (truth_to_hyp[i] < 0) rows.push_back(i);
    for (int j = 0; j < m; ++j)
      if (hyp_to_truth[j] < 0) cols.push_back(j);
    if (!rows.empty() && !cols.empty()) {
      Eigen::MatrixXd cost(rows.size(), cols.size());
      for (size_t a = 0; a < rows.size(); ++a)
        for (size_t b = 0; b < cols.size(); ++b) {
          const double d = distance(rows[a], cols[b]);
          cost(a, b) = d < threshold_m ? d : std::numeric_limits<double>::infinity();
        }
      const AssignmentResult assignment = SolveAssignment(cost);
      for (size_t a = 0; a < rows.size(); ++a) {
        const int b = assignment.row_to_col[a];
        if (b < 0) continue;
        const int i = rows[a], j = cols[b];
        truth_to_hyp[i] = j;
        hyp_to_truth[j] = i;
        const auto it = last_match.find(frame.truth[i].id);
        if (it != last_match.end() && it->second != frame.hypotheses[j].id) ++r.id_switches;
      }
    }
    // 3. Count.
    previous.clear();
    for (int i = 0; i < n; ++i) {
      const int j = truth_to_hyp[i];
      if (j < 0) {
        ++r.false_negatives;
        continue;
      }
      ++r.matches;
      const double d = distance(i, j);
      sum_distance += d;
      sum_squared += d * d;
      previous[frame.truth[i].id] = frame.hypotheses[j].id;
      last_match[frame.truth[i].id] = frame.hypotheses[j].id;
    }
    r.false_positives +=
        m - std::count_if(hyp_to_truth.begin(), hyp_to_truth.end(), [](int i) { return i >= 0; });
  }
  r.mota = r.num_truth > 0
               ? 1.0 - static_cast<double>(r.false_negatives + r.false_positives + r.id_switches) /
                           r.num_truth
               : 0.0;
  r.motp_m = r.matches > 0 ? sum_distance / r.matches : 0.0;
  r.rmse_m = r.matches > 0 ? std::sqrt(sum_squared / r.matches) : 0.0;
  return r;
}

IdentityResult ComputeIdentityMetrics(const std::vector<MotFrame>& input, double threshold_m) {
  const std::vector<MotFrame> frames = WithoutDontCare(input, threshold_m);
  std::map<std::int64_t, int> truth_index, hyp_index;
  std::vector<std::int64_t> truth_count, hyp_count;
  std::map<std::pair<int, int>, std::int64_t> coincide;  // (truth, hyp) -> frames
  for (const MotFrame& frame : frames) {
    CheckUniqueIds(frame.truth, "truth");
    CheckUniqueIds(frame.hypotheses, "hypothesis");
    auto index = [](std::map<std::int64_t, int>& map, std::vector<std::int64_t>& count,
                    std::int64_t id) {
      auto [it, inserted] = map.emplace(id, static_cast<int>(count.size()));
      if (inserted) count.push_back(0);
      ++count[it->second];
      return it->second;
    };
    std::vector<int> ti, hi;
    for (const auto& o : frame.truth) ti.push_back(index(truth_index, truth_count, o.id));
    for (const auto& o : frame.hypotheses) hi.push_back(index(hyp_index, hyp_count, o.id));
    for (size_t a = 0; a < frame.truth.size(); ++a)
      for (size_t b = 0; b < frame.hypotheses.size(); ++b)
        if ((frame.truth[a].position - frame.hypotheses[b].position).norm() < threshold_m)
          ++coincide[{ti[a], hi[b]}];
  }
  IdentityResult r;
  std::int64_t total_truth = 0, total_hyp = 0;
  for (auto c : truth_count) total_truth += c;
  for (auto c : hyp_count) total_hyp += c;
  if (!truth_count.empty() && !hyp_count.empty()) {
    // Maximise the coinciding frames: minimise their negation; pairs that
    // never coincide may be matched at zero gain, which changes nothing.
    Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(truth_count.size(), hyp_count.size());
    for (const auto& [key, count] : coincide)
      cost(key.first, key.second) = -static_cast<double>(count);
    const AssignmentResult assignment = SolveAssignment(cost);
    for (size_t i = 0; i < truth_count.size(); ++i) {
      const int j = assignment.row_to_col[i];
      if (j < 0) continue;
      const auto it = coincide.find({static_cast<int>(i), j});
      if (it != coincide.end()) r.idtp += it->second;
    }
  }
  r.idfn = total_truth - r.idtp;
  r.idfp = total_hyp - r.idtp;
  const std::int64_t denominator = total_truth + total_hyp;
  r.idf1 = denominator > 0 ? 2.0 * r.idtp / denominator : 0.0;
  r.idp = total_hyp > 0 ? static_cast<double>(r.idtp) / total_hyp : 0.0;
  r.idr = total_truth > 0 ? static_cast<double>(r.idtp) / total_truth : 0.0;
  return r;
}

}  // namespace skywatch::metrics
