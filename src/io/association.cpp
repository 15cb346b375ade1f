#include "io/association.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "io/text_table.hpp"

namespace ilslam {

std::vector<std::pair<std::size_t, std::size_t>> associateStamps(const std::vector<double>& first,
                                                                 const std::vector<double>& second,
                                                                 const AssociationOptions& options) {
  // Candidates are found through the sorted second list (a window search instead of associate.py's all-pairs
  // loop); the greedy order is the same: (|dt|, a, b) ascending.
  std::vector<std::size_t> order(second.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return second[x] < second[y]; });
  std::vector<double> sorted(second.size());
  for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = second[order[k]] + options.offset;

  struct Candidate {
    double diff;
    std::size_t i, j;
  };
  std::vector<Candidate> candidates;
  // The window is widened by a hair so that rounding in (b + offset) never drops a pair that the exact test keeps.
  const double slack = options.max_difference * (1.0 + 1e-9) + 1e-9;
  for (std::size_t i = 0; i < first.size(); ++i) {
    const double a = first[i];
    auto lo = std::lower_bound(sorted.begin(), sorted.end(), a - slack);
    for (auto it = lo; it != sorted.end() && *it <= a + slack; ++it) {
      const std::size_t j = order[static_cast<std::size_t>(it - sorted.begin())];
      const double diff = std::abs(a - (second[j] + options.offset));
      if (diff < options.max_difference) candidates.push_back({diff, i, j});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
    return std::make_tuple(x.diff, first[x.i], second[x.j]) < std::make_tuple(y.diff, first[y.i], second[y.j]);
  });

  std::vector<char> used_first(first.size(), 0), used_second(second.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  for (const auto& c : candidates) {
    if (used_first[c.i] || used_second[c.j]) continue;
    used_first[c.i] = used_second[c.j] = 1;
    matches.emplace_back(c.i, c.j);
  }
  std::sort(matches.begin(), matches.end(), [&](const auto& x, const auto& y) {
    return std::make_pair(first[x.first], second[x.second]) < std::make_pair(first[y.first], second[y.second]);
  });
  return matches;
}

std::vector<StampedEntry> readStampedList(const std::filesystem::path& file, Warnings* warnings) {
  std::vector<StampedEntry> entries;
  std::unordered_map<double, std::size_t> index_of;
  int repeated = 0;
  for (auto& row : readTextTable(file)) {
    if (row.fields.size() < 2) {
      // associate.py silently drops such lines; we say so, since it is usually a truncated file.
      if (warnings) warnings->add(file, row.line, "line has a time stamp but no value; skipped");
      continue;
    }
    StampedEntry e;
    e.stamp = parseNumber(file, row.line, row.fields[0], "the time stamp");
    if (!std::isfinite(e.stamp)) throw InputError(file, row.line, "time stamp is not finite: '" + row.fields[0] + "'");
    e.values.assign(row.fields.begin() + 1, row.fields.end());
    e.line = row.line;
    auto [it, inserted] = index_of.emplace(e.stamp, entries.size());
    if (inserted) {
      entries.push_back(std::move(e));
    } else {
      if (warnings && repeated++ < 3)
        warnings->add(file, row.line,
                      fmt::format("time stamp {:.6f} repeats line {}; the later line is used", e.stamp,
                                  entries[it->second].line));
      entries[it->second] = std::move(e);
    }
  }
  if (warnings && repeated > 3)
    warnings->add(file, 0, fmt::format("{} repeated time stamps in all (later lines used)", repeated));
  return entries;
}

std::vector<std::string> formatAssociations(const std::vector<StampedEntry>& first,
                                            const std::vector<StampedEntry>& second,
                                            const AssociationOptions& options, bool first_only) {
  std::vector<double> a(first.size()), b(second.size());
  for (std::size_t i = 0; i < first.size(); ++i) a[i] = first[i].stamp;
  for (std::size_t j = 0; j < second.size(); ++j) b[j] = second[j].stamp;
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t k = 0; k < v.size(); ++k) s += (k ? " " : "") + v[k];
    return s;
  };
  std::vector<std::string> lines;
  for (auto [i, j] : associateStamps(a, b, options)) {
    if (first_only)
      lines.push_back(fmt::format("{:f} {}", a[i], join(first[i].values)));
    else
      lines.push_back(fmt::format("{:f} {} {:f} {}", a[i], join(first[i].values), b[j] - options.offset,
                                  join(second[j].values)));
  }
  return lines;
}

}  // namespace ilslam
