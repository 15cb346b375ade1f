#include "bench/bench_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

namespace ilslam::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return kNaN;
    at = &(*at)[key];
  }
  return at->is_number() ? at->get<double>() : kNaN;
}

std::string displayName(const std::string& method) {
  static const std::map<std::string, std::string> names = {{"orbslam3", "ORB-SLAM3-like"},
                                                           {"o3l", "O3L"},
                                                           {"aware", "aware (ours)"},
                                                           {"paper", "paper preset"},
                                                           {"no-loop", "aware, --no-loop"}};
  const auto it = names.find(method);
  return it == names.end() ? method : it->second;
}

// The cells of one sequence and method.
std::vector<const CellResult*> cellsOf(const BenchResult& r, const std::string& sequence, const std::string& method) {
  std::vector<const CellResult*> v;
  for (const auto& c : r.cells)
    if (c.sequence == sequence && c.method == method) v.push_back(&c);
  return v;
}

Spread metric(const std::vector<const CellResult*>& cells, double CellFigures::*field) {
  std::vector<double> v;
  for (const auto* c : cells)
    if (c->ok) v.push_back(figuresOf(c->stats).*field);
  return spreadOf(std::move(v));
}

// "3.8" or, over several runs, "3.8 [3.5-4.4]" (scale: 1000 for mm); "-" without a value.
std::string shown(const Spread& s, double scale, int decimals, bool with_spread) {
  if (s.n == 0) return "-";
  std::string t = fmt::format("{:.{}f}", s.median * scale, decimals);
  if (with_spread && s.n > 1) t += fmt::format(" [{:.{}f}-{:.{}f}]", s.min * scale, decimals, s.max * scale, decimals);
  return t;
}

bool hasMethod(const Suite& s, const std::string& name) {
  return std::any_of(s.methods.begin(), s.methods.end(), [&](const MethodSpec& m) { return m.name == name; });
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csvNumber(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

// Table I / II shape: for each of ATE and translational RPE, RMSE and S.D. (metres) per method, and the
// improvement of the later methods over `baseline` when given.
std::string paperShapedTable(const Suite& suite, const BenchResult& r, const std::vector<std::string>& methods,
                             const std::string& baseline) {
  std::string t;
  const bool spread = suite.runs > 1;
  for (const auto& [title, rmse, sd] :
       {std::tuple{"ATE (m)", &CellFigures::ate_rmse, &CellFigures::ate_std},
        std::tuple{"translational RPE, 1 s (m)", &CellFigures::rpe_rmse, &CellFigures::rpe_std}}) {
    t += fmt::format("| {} | ", title);
    std::string rule = "|---|";
    for (const auto& m : methods) {
      t += fmt::format("{} RMSE | S.D. | ", displayName(m));
      rule += "---|---|";
      if (!baseline.empty() && m != baseline) t += "improvement | ", rule += "---|";
    }
    t.pop_back();  // the space after the last '|'
    t += fmt::format("\n{}\n", rule);
    for (const auto& q : suite.sequences) {
      t += "| " + q.name + " | ";
      const Spread base = baseline.empty() ? Spread{} : metric(cellsOf(r, q.name, baseline), rmse);
      for (const auto& m : methods) {
        const auto cells = cellsOf(r, q.name, m);
        const Spread e = metric(cells, rmse);
        t += shown(e, 1, 4, spread) + " | " + shown(metric(cells, sd), 1, 4, false) + " | ";
        if (!baseline.empty() && m != baseline)
          t += (base.n && e.n ? fmt::format("{:.1f} %", improvementPercent(base.median, e.median)) : "-") + " | ";
      }
      t.pop_back();
      t += "\n";
    }
    t += "\n";
  }
  return t;
}

// The header and rule of a table with a row per sequence and a column per method.
std::string methodColumnsHeader(const Suite& suite) {
  std::string head = "| sequence |", rule = "|---|";
  for (const auto& m : suite.methods) head += fmt::format(" {} |", displayName(m.name)), rule += "---|";
  return head + "\n" + rule + "\n";
}

// One row per sequence, one cell per method: `cellText` of that sequence's and method's cells.
std::string rowsPerSequence(const Suite& suite, const BenchResult& r,
                            const std::function<std::string(const std::vector<const CellResult*>&)>& cellText) {
  std::string t;
  for (const auto& q : suite.sequences) {
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) about `"literal" + std::string&&` here.
    t.append("| ").append(q.name).append(" |");
    for (const auto& m : suite.methods) t.append(" ").append(cellText(cellsOf(r, q.name, m.name))).append(" |");
    t += "\n";
  }
  return t;
}

// Loops closed / of them false / loop candidates rejected / maps / merges / of them wrong / relocalisations per cell
// (medians over the runs; '-' where stats.json has no such entry: "false" and "wrong" need ground truth), then the
// sums over every run of every sequence, how many sequences closed a loop at all, and in how many a loop or a merge
// was wrong (its measured relative pose against the truth: eval/place_match_error.hpp). The real fr3 paths go back
// and forth, so a sequence without a planned revisit can close a right loop. Only when some run reports loop
// closing (stats.json "loop").
std::string backEndTable(const Suite& suite, const BenchResult& r) {
  const bool any = std::any_of(r.cells.begin(), r.cells.end(), [](const CellResult& c) {
    return c.ok && c.stats.is_object() && c.stats.contains("loop");
  });
  if (!any) return "";
  const std::vector<double CellFigures::*> fields = {
      &CellFigures::loops_closed, &CellFigures::false_loops,  &CellFigures::loop_rejected,  &CellFigures::maps,
      &CellFigures::merges,       &CellFigures::wrong_merges, &CellFigures::relocalisations};
  auto count = [](const Spread& s) { return s.n ? fmt::format("{:g}", s.median) : std::string("-"); };
  std::string t =
      "\n## Back end: loops closed / of them false / loop candidates rejected / maps / merges / of them wrong / "
      "relocalisations\n\n" +
      methodColumnsHeader(suite) + rowsPerSequence(suite, r, [&](const auto& cells) {
        std::string cell;
        for (const auto field : fields) cell += (cell.empty() ? "" : " / ") + count(metric(cells, field));
        return cell;
      });
  std::string sums = "| all runs: sums |", with_loops = "| sequences with a loop closed |",
              with_wrong = "| sequences with a false loop or a wrong merge |";
  for (const auto& m : suite.methods) {
    std::string cell;
    for (const auto field : fields) {
      double sum = 0;
      int n = 0;
      for (const auto& c : r.cells)
        if (c.method == m.name && c.ok)
          if (const double v = figuresOf(c.stats).*field; std::isfinite(v)) sum += v, ++n;
      cell += (cell.empty() ? "" : " / ") + (n ? fmt::format("{:g}", sum) : std::string("-"));
    }
    sums += " " + cell + " |";
    int looped = 0, wrong = 0, seen = 0;
    for (const auto& q : suite.sequences) {
      const auto cells = cellsOf(r, q.name, m.name);
      if (std::none_of(cells.begin(), cells.end(), [](const CellResult* c) { return c->ok; })) continue;
      ++seen;
      looped += std::any_of(cells.begin(), cells.end(),
                            [](const CellResult* c) { return c->ok && figuresOf(c->stats).loops_closed > 0; });
      wrong += std::any_of(cells.begin(), cells.end(), [](const CellResult* c) {
        if (!c->ok) return false;
        const CellFigures f = figuresOf(c->stats);
        return f.false_loops > 0 || f.wrong_merges > 0;
      });
    }
    with_loops += fmt::format(" {} of {} |", looped, seen);
    with_wrong += fmt::format(" {} of {} |", wrong, seen);
  }
  return t + sums + "\n" + with_loops + "\n" + with_wrong + "\n";
}

// Relocalisation after each kidnap gap (stats.json "kidnaps"): per trial and method the seconds from the first
// frame past the gap to the relocalisation ("new map" / "none" when there was none before the next gap), then per
// method the recall (relocalised within 1 s and within kRightRelocalisationM of the truth, or without ground truth
// to judge) over every gap of every run, the wrong relocalisations, the median and largest delay, and the largest
// error of a relocalised frame. Only when some run reports gaps.
constexpr double kRightRelocalisationM = 0.05;
std::string kidnapTable(const Suite& suite, const BenchResult& r) {
  auto gapsOf = [](const CellResult& c) {
    return c.ok && c.stats.is_object() && c.stats.contains("kidnaps") && c.stats["kidnaps"].is_array()
               ? c.stats["kidnaps"]
               : nlohmann::json::array();
  };
  if (std::none_of(r.cells.begin(), r.cells.end(), [&](const CellResult& c) { return !gapsOf(c).empty(); })) return "";
  auto delay = [](const nlohmann::json& g, const char* key) { return number(g, {key}); };
  std::string t = "\n## Kidnap: seconds from coming back to relocalising (run 1; every gap of the trial)\n\n" +
                  methodColumnsHeader(suite) + rowsPerSequence(suite, r, [&](const auto& cells) {
                    std::string cell;
                    if (!cells.empty())
                      for (const auto& g : gapsOf(*cells.front())) {
                        const double d = delay(g, "relocalised_after_s"), e = delay(g, "relocalisation_error_m");
                        std::string one = std::isfinite(d)                             ? fmt::format("{:.2f}", d)
                                          : std::isfinite(delay(g, "new_map_after_s")) ? std::string("new map")
                                                                                       : std::string("none");
                        if (std::isfinite(e) && e > kRightRelocalisationM)
                          one += fmt::format(" ({:.0f} mm off)", 1000 * e);
                        cell += (cell.empty() ? "" : ", ") + one;
                      }
                    return cell.empty() ? std::string("-") : cell;
                  });
  std::string recall = "| relocalised within 1 s, within 5 cm of the truth |",
              wrong = "| wrong relocalisations (more than 5 cm off) |", med = "| delay: median / max (s) |",
              err = "| largest error of a relocalised frame |";
  for (const auto& m : suite.methods) {
    int gaps = 0, within = 0, off = 0;
    std::vector<double> delays;
    double worst = kNaN;
    for (const auto& c : r.cells)
      if (c.method == m.name)
        for (const auto& g : gapsOf(c)) {
          ++gaps;
          const double d = delay(g, "relocalised_after_s"), e = delay(g, "relocalisation_error_m");
          const bool right = !std::isfinite(e) || e <= kRightRelocalisationM;
          if (std::isfinite(d)) delays.push_back(d), within += d <= 1.0 && right, off += !right;
          if (std::isfinite(e) && !(e <= worst)) worst = e;
        }
    recall += gaps ? fmt::format(" {} of {} ({:.0f} %) |", within, gaps, 100.0 * within / gaps) : std::string(" - |");
    wrong += fmt::format(" {} |", off);
    const Spread s = spreadOf(delays);
    med += s.n ? fmt::format(" {:.2f} / {:.2f} |", s.median, s.max) : std::string(" - |");
    err += std::isfinite(worst) ? fmt::format(" {:.0f} mm |", 1000 * worst) : std::string(" - |");
  }
  return t + recall + "\n" + wrong + "\n" + med + "\n" + err + "\n";
}

}  // namespace

CellFigures figuresOf(const nlohmann::json& st) {
  CellFigures f;
  const double frames = number(st, {"frames"});
  f.tracked_share = frames > 0 ? number(st, {"frames_tracked"}) / frames : kNaN;
  f.lost_events = static_cast<int>(std::isfinite(number(st, {"lost_events"})) ? number(st, {"lost_events"}) : 0);
  f.ate_rmse = number(st, {"ate", "rmse"});
  f.ate_std = number(st, {"ate", "std"});
  f.rpe_rmse = number(st, {"rpe", "trans_rmse"});
  f.rpe_std = number(st, {"rpe", "trans_std"});
  f.rpe_rot_deg = number(st, {"rpe", "rot_rmse"});
  f.point_line_share = number(st, {"lines", "point_line_share"});
  f.ms_per_frame = number(st, {"time_ms", "frame", "median"});
  f.lines_ms = number(st, {"lines", "time_ms_per_frame"});
  const double wall = number(st, {"wall_s"});
  f.fps = wall > 0 ? frames / wall : kNaN;
  f.loops_closed = number(st, {"loop", "loops_closed"});
  f.loop_candidates = number(st, {"loop", "candidates"});
  f.loop_rejected = number(st, {"loop", "rejected"});
  f.maps = number(st, {"atlas", "maps"});
  f.merges = number(st, {"atlas", "merges"});
  if (!std::isfinite(f.merges)) f.merges = number(st, {"atlas", "maps_merged"});  // the name stats.json has now
  f.relocalisations = number(st, {"relocalisations"});
  f.false_loops = number(st, {"loop", "false_loops"});
  f.wrong_merges = number(st, {"atlas", "wrong_merges"});
  return f;
}

Spread spreadOf(std::vector<double> v) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

double improvementPercent(double base, double ours) { return base != 0 ? 100.0 * (base - ours) / base : kNaN; }

std::string cellsCsv(const BenchResult& r) {
  std::string t =
      "sequence,method,run,ok,tracked_share,lost_events,ate_rmse_m,ate_std_m,rpe_trans_rmse_m,"
      "rpe_trans_std_m,rpe_rot_rmse_deg,point_line_share,ms_per_frame_median,lines_ms_per_frame,fps,"
      "loops_closed,loop_candidates,loop_rejected,maps,merges,relocalisations,false_loops,wrong_merges,error\n";
  for (const auto& c : r.cells) {
    const CellFigures f =
        c.ok ? figuresOf(c.stats) : CellFigures{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN,
                                                0,    kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    t += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csvField(c.sequence),
                     csvField(c.method), c.run, c.ok ? 1 : 0, csvNumber(f.tracked_share),
                     c.ok ? std::to_string(f.lost_events) : "", csvNumber(f.ate_rmse), csvNumber(f.ate_std),
                     csvNumber(f.rpe_rmse), csvNumber(f.rpe_std), csvNumber(f.rpe_rot_deg),
                     csvNumber(f.point_line_share), csvNumber(f.ms_per_frame), csvNumber(f.lines_ms), csvNumber(f.fps),
                     csvNumber(f.loops_closed), csvNumber(f.loop_candidates), csvNumber(f.loop_rejected),
                     csvNumber(f.maps), csvNumber(f.merges), csvNumber(f.relocalisations), csvNumber(f.false_loops),
                     csvNumber(f.wrong_merges), csvField(c.error));
  }
  return t;
}

std::string summaryCsv(const Suite& suite, const BenchResult& r) {
  std::string t = "sequence,method,runs_ok,runs_failed";
  const std::vector<std::pair<const char*, double CellFigures::*>> fields = {
      {"ate_rmse_m", &CellFigures::ate_rmse},
      {"ate_std_m", &CellFigures::ate_std},
      {"rpe_trans_rmse_m", &CellFigures::rpe_rmse},
      {"rpe_trans_std_m", &CellFigures::rpe_std},
      {"tracked_share", &CellFigures::tracked_share},
      {"point_line_share", &CellFigures::point_line_share},
      {"ms_per_frame_median", &CellFigures::ms_per_frame},
      {"fps", &CellFigures::fps},
      {"loops_closed", &CellFigures::loops_closed},
      {"loop_candidates", &CellFigures::loop_candidates},
      {"loop_rejected", &CellFigures::loop_rejected},
      {"maps", &CellFigures::maps},
      {"merges", &CellFigures::merges},
      {"relocalisations", &CellFigures::relocalisations},
      {"false_loops", &CellFigures::false_loops},
      {"wrong_merges", &CellFigures::wrong_merges}};
  for (const auto& [name, field] : fields) t += fmt::format(",{0}_median,{0}_min,{0}_max", name);
  t += "\n";
  for (const auto& q : suite.sequences)
    for (const auto& m : suite.methods) {
      const auto cells = cellsOf(r, q.name, m.name);
      const auto ok = std::count_if(cells.begin(), cells.end(), [](const CellResult* c) { return c->ok; });
      t += fmt::format("{},{},{},{}", csvField(q.name), csvField(m.name), ok, cells.size() - ok);
      for (const auto& [name, field] : fields) {
        const Spread s = metric(cells, field);
        t += s.n ? fmt::format(",{},{},{}", csvNumber(s.median), csvNumber(s.min), csvNumber(s.max)) : ",,,";
      }
      t += "\n";
    }
  return t;
}

std::string markdownTables(const Suite& suite, const BenchResult& r) {
  const bool spread = suite.runs > 1;
  std::string t = fmt::format(
      "# ilslam bench: suite {}\n\n{} run{} per cell, {}{}. Medians over the runs{}; a failed run counts in none.\n\n",
      suite.name, suite.runs, suite.runs > 1 ? "s" : "", suite.deterministic ? "--deterministic" : "threaded",
      suite.max_frames ? fmt::format(", the first {} frames of each sequence", suite.max_frames) : std::string(),
      spread ? " [min-max]" : "");
  t += "## Accuracy: ATE RMSE / translational RPE (1 s) RMSE, mm\n\n" + methodColumnsHeader(suite);
  for (const auto& q : suite.sequences) {
    t += "| " + q.name + " |";
    for (const auto& m : suite.methods) {
      const auto cells = cellsOf(r, q.name, m.name);
      std::string cell = shown(metric(cells, &CellFigures::ate_rmse), 1000, 1, spread) + " / " +
                         shown(metric(cells, &CellFigures::rpe_rmse), 1000, 1, spread);
      const Spread tracked = metric(cells, &CellFigures::tracked_share);
      if (tracked.n && tracked.min < 0.995) cell += fmt::format(" ({:.0f} % tracked)", 100 * tracked.min);
      const auto failed = std::count_if(cells.begin(), cells.end(), [](const CellResult* c) { return !c->ok; });
      if (failed) cell += fmt::format(" ({} failed)", failed);
      t += " " + cell + " |";
    }
    t += "\n";
  }
  t += "\n## Lines and time: Point-Line frames / ms per frame (median)\n\n" + methodColumnsHeader(suite);
  for (const auto& q : suite.sequences) {
    t += "| " + q.name + " |";
    for (const auto& m : suite.methods) {
      const auto cells = cellsOf(r, q.name, m.name);
      const Spread pl = metric(cells, &CellFigures::point_line_share);
      t += fmt::format(" {} / {} |", pl.n ? fmt::format("{:.1f} %", 100 * pl.median) : std::string("-"),
                       shown(metric(cells, &CellFigures::ms_per_frame), 1, 1, false));
    }
    t += "\n";
  }
  t += backEndTable(suite, r);
  t += kidnapTable(suite, r);
  if (hasMethod(suite, "orbslam3") && hasMethod(suite, "aware")) {
    std::vector<std::string> ms = {"orbslam3", "aware"};
    if (hasMethod(suite, "paper")) ms.push_back("paper");
    t += "\n## Shaped like the paper's Table I: ORB-SLAM3-like against ours (improvement over ORB-SLAM3-like)\n\n";
    t += paperShapedTable(suite, r, ms, "orbslam3");
  }
  if (hasMethod(suite, "o3l") && hasMethod(suite, "aware")) {
    std::vector<std::string> ms = {"o3l"};
    if (hasMethod(suite, "always")) ms.push_back("always");
    ms.push_back("aware");
    if (hasMethod(suite, "paper")) ms.push_back("paper");
    t += "## Shaped like the paper's Table II: lines always (O3L: without removal) against feature-aware lines\n\n";
    t += paperShapedTable(suite, r, ms, "");
  }
  return t;
}

}  // namespace ilslam::bench
