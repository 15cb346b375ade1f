#include "dynamic/detections_file.hpp"

#include <cmath>

#include "io/errors.hpp"
#include "io/text_table.hpp"

namespace ilslam {

DetectionsFile DetectionsFile::read(const std::filesystem::path& file) {
  DetectionsFile d;
  for (const auto& row : readTextTable(file)) {
    const auto& f = row.fields;
    if (f.size() < 7)
      throw InputError(
          file, row.line,
          "expected 'timestamp class_name score x1 y1 x2 y2', found " + std::to_string(f.size()) + " field(s)");
    const std::size_t n = f.size();
    Detection det;
    const double stamp = parseNumber(file, row.line, f[0], "the time stamp");
    // Class names may contain spaces ("traffic light"): everything between the stamp and the last 5 numbers.
    for (std::size_t k = 1; k + 5 < n; ++k) det.class_name += (k > 1 ? " " : "") + f[k];
    det.class_id = cocoClassIndex(det.class_name);
    det.score = static_cast<float>(parseNumber(file, row.line, f[n - 5], "the score"));
    const double x1 = parseNumber(file, row.line, f[n - 4], "x1"), y1 = parseNumber(file, row.line, f[n - 3], "y1");
    const double x2 = parseNumber(file, row.line, f[n - 2], "x2"), y2 = parseNumber(file, row.line, f[n - 1], "y2");
    if (!std::isfinite(stamp) || !std::isfinite(x1) || !std::isfinite(y1) || !std::isfinite(x2) || !std::isfinite(y2))
      throw InputError(file, row.line, "values must be finite");
    if (x2 < x1 || y2 < y1) throw InputError(file, row.line, "expected x1 <= x2 and y1 <= y2");
    if (det.score < 0 || det.score > 1) throw InputError(file, row.line, "score must be between 0 and 1");
    det.box = cv::Rect2f(static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2 - x1),
                         static_cast<float>(y2 - y1));
    d.by_stamp_[stamp].push_back(det);
  }
  return d;
}

std::vector<Detection> DetectionsFile::at(double t, double tolerance) const {
  if (by_stamp_.empty()) return {};
  auto it = by_stamp_.lower_bound(t);
  auto best = by_stamp_.end();
  double best_dt = tolerance;
  for (auto c : {it, it == by_stamp_.begin() ? by_stamp_.end() : std::prev(it)}) {
    if (c == by_stamp_.end()) continue;
    const double dt = std::abs(c->first - t);
    if (dt <= best_dt) best_dt = dt, best = c;
  }
  return best == by_stamp_.end() ? std::vector<Detection>() : best->second;
}

}  // namespace ilslam
