#include "io/association.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "io/text_table.hpp"

namespace ilslam {

std::vector<std::pair<std::size_t, std::size_t>> associateStamps(const std::vector<double>& first,
                                                                 const std::vector<double>& second,
                                                                 const AssociationOptions& options) {
  // associate.py sorts all candidate pairs (|a - (b + offset)|, a, b) and takes them greedily, each stamp at most
  // once: quadratic in time and memory for a large maximum difference. The same matching in O(n log n): put both
  // lists on one time line; the best remaining pair is always two neighbours there (anything between them would
  // be closer to one of the two; stamps are unique within a list). So only neighbouring pairs are candidates: take
  // the best from a heap, unlink both stamps, and their outer neighbours become a new candidate.
  struct Node {
    double t;           // the stamp on the common time line (second list: b + offset)
    std::size_t index;  // into first or second
    bool second;
  };
  std::vector<Node> line;
  line.reserve(first.size() + second.size());
  for (std::size_t i = 0; i < first.size(); ++i) line.push_back({first[i], i, false});
  for (std::size_t j = 0; j < second.size(); ++j) line.push_back({second[j] + options.offset, j, true});
  std::sort(line.begin(), line.end(), [](const Node& x, const Node& y) {
    return std::tie(x.t, x.second, x.index) < std::tie(y.t, y.second, y.index);
  });
  const std::size_t n = line.size(), none = n;
  std::vector<std::size_t> prev(n), next(n);
  for (std::size_t k = 0; k < n; ++k) prev[k] = k == 0 ? none : k - 1, next[k] = k + 1 < n ? k + 1 : none;

  struct Candidate {
    double diff;
    std::size_t i, j;         // into first, second
    std::size_t left, right;  // positions on the line
  };
  // The greedy order of associate.py: (|dt|, a, b) ascending; the heap's top is the smallest.
  auto after = [&](const Candidate& x, const Candidate& y) {
    return std::make_tuple(x.diff, first[x.i], second[x.j]) > std::make_tuple(y.diff, first[y.i], second[y.j]);
  };
  std::priority_queue<Candidate, std::vector<Candidate>, decltype(after)> heap(after);
  auto consider = [&](std::size_t l, std::size_t r) {
    if (l == none || r == none || line[l].second == line[r].second) return;
    const std::size_t i = line[l].second ? line[r].index : line[l].index;
    const std::size_t j = line[l].second ? line[l].index : line[r].index;
    const double diff = std::abs(first[i] - (second[j] + options.offset));
    if (diff < options.max_difference) heap.push({diff, i, j, l, r});
  };
  for (std::size_t k = 0; k + 1 < n; ++k) consider(k, k + 1);

  std::vector<char> used(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  while (!heap.empty()) {
    const Candidate c = heap.top();
    heap.pop();
    // Two unused stamps that were neighbours still are (unlinking never puts anything between them).
    if (used[c.left] || used[c.right]) continue;
    used[c.left] = used[c.right] = 1;
    matches.emplace_back(c.i, c.j);
    const std::size_t l = prev[c.left], r = next[c.right];
    if (l != none) next[l] = r;
    if (r != none) prev[r] = l;
    consider(l, r);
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
                                            const std::vector<StampedEntry>& second, const AssociationOptions& options,
                                            bool first_only) {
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
    if (first_only) lines.push_back(fmt::format("{:f} {}", a[i], join(first[i].values)));
    else
      lines.push_back(
          fmt::format("{:f} {} {:f} {}", a[i], join(first[i].values), b[j] - options.offset, join(second[j].values)));
  }
  return lines;
}

}  // namespace ilslam
