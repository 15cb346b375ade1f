#include "io/trajectory_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/text_table.hpp"

namespace ilslam {

Trajectory readTrajectory(const std::filesystem::path& file, Warnings* warnings) {
  Warnings local;
  Warnings& w = warnings ? *warnings : local;
  std::map<double, std::pair<StampedPose, int>> by_stamp;  // stamp -> pose, line
  double previous = -INFINITY;
  int non_increasing = 0, repeated = 0, skipped_nan = 0, skipped_zero = 0, extra_fields = 0, normalised = 0;
  static const char* names[] = {"the time stamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};

  for (const auto& row : readTextTable(file)) {
    if (row.fields.size() < 8)
      throw InputError(file, row.line,
                       fmt::format("expected 8 values 'timestamp tx ty tz qx qy qz qw', found {}", row.fields.size()));
    if (row.fields.size() > 8 && extra_fields++ == 0)
      w.add(file, row.line, fmt::format("{} values on the line; only the first 8 are used", row.fields.size()));
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = parseNumber(file, row.line, row.fields[k], names[k]);
    if (std::any_of(v, v + 8, [](double x) { return std::isnan(x) || std::isinf(x); })) {
      if (skipped_nan++ < 3) w.add(file, row.line, "line has NaN or infinite values; skipped");
      continue;
    }
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (norm == 0.0) {
      if (skipped_zero++ < 3) w.add(file, row.line, "quaternion is all zero; line skipped");
      continue;
    }
    if (std::abs(norm - 1.0) > 1e-3 && normalised++ < 3)
      w.add(file, row.line, fmt::format("quaternion has norm {:.6f}, not 1; it is normalised", norm));
    if (v[0] < previous && non_increasing++ < 3)
      w.add(file, row.line,
            fmt::format("time stamp {:.6f} is before the previous line's; poses are used in time "
                        "order",
                        v[0]));
    previous = std::max(previous, v[0]);

    StampedPose p;
    p.timestamp = v[0];
    p.translation = {v[1], v[2], v[3]};
    p.rotation = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized();
    auto it = by_stamp.find(v[0]);
    if (it != by_stamp.end()) {
      if (repeated++ < 3)
        w.add(file, row.line,
              fmt::format("time stamp {:.6f} repeats line {}; the later line is used", v[0], it->second.second));
      it->second = {p, row.line};
    } else {
      by_stamp.emplace(v[0], std::make_pair(p, row.line));
    }
  }
  if (skipped_nan > 3) w.add(file, 0, fmt::format("{} lines with NaN values skipped in all", skipped_nan));
  if (skipped_zero > 3) w.add(file, 0, fmt::format("{} lines with zero quaternions skipped in all", skipped_zero));
  if (normalised > 3) w.add(file, 0, fmt::format("{} non-unit quaternions normalised in all", normalised));
  if (repeated > 3) w.add(file, 0, fmt::format("{} repeated time stamps in all (later lines used)", repeated));
  if (non_increasing > 3) w.add(file, 0, fmt::format("{} non-increasing time stamps in all", non_increasing));

  Trajectory out;
  out.reserve(by_stamp.size());
  for (auto& [stamp, entry] : by_stamp) out.push_back(entry.first);
  return out;
}

void writeTrajectory(const std::filesystem::path& file, const Trajectory& trajectory, const std::string& comment) {
  std::string text;
  std::size_t start = 0;
  while (start < comment.size()) {  // each line of the comment becomes a '#' line
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    text += "# " + comment.substr(start, end - start) + "\n";
    start = end + 1;
  }
  text += "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : trajectory) {
    const Eigen::Quaterniond q = p.rotation.normalized();
    text += fmt::format("{:.6f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", p.timestamp, p.translation.x(),
                        p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w());
  }
  writeFileAtomically(file, text);
}

}  // namespace ilslam
