// `ilslam bench`: suite files, resumable cells run as their own processes, and the tables' arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "bench/bench_runner.hpp"
#include "bench/bench_tables.hpp"
#include "bench/suite.hpp"
#include "helpers/rendered_sequence.hpp"
#include "helpers/temp_dir.hpp"
#include "io/errors.hpp"
#include "sim/sequence.hpp"

using namespace ilslam;
using namespace ilslam::bench;

namespace {

nlohmann::json stats(double ate, double ate_std, double rpe, double point_line = 0, int tracked = 100) {
  return {{"frames", 100},
          {"frames_tracked", tracked},
          {"partial", false},
          {"lost_events", 0},
          {"wall_s", 10.0},
          {"ate", {{"rmse", ate}, {"std", ate_std}}},
          {"rpe", {{"trans_rmse", rpe}, {"trans_std", rpe / 2}, {"rot_rmse", 0.5}}},
          {"lines", {{"point_line_share", point_line}, {"time_ms_per_frame", 1.0}}},
          {"time_ms", {{"frame", {{"median", 30.0}}}}}};
}

CellResult cell(const std::string& seq, const std::string& method, int run, nlohmann::json st) {
  CellResult c;
  c.sequence = seq;
  c.method = method;
  c.run = run;
  c.ok = !st.is_null();
  c.stats = std::move(st);
  if (!c.ok) c.error = "exit status 1: error: boom";
  return c;
}

InputError loadError(const test::TempDir& dir, const std::string& text) {
  const auto file = dir.write("suite.yaml", text);
  try {
    loadSuite(file);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError(file, 0, "");
}

}  // namespace

TEST(BenchTables, MediansSpreadsAndTheImprovementOverTheBaseline) {
  Suite s;
  s.name = "t";
  s.runs = 3;
  s.sequences = {SequenceSpec{"seq", {}, "walking_xyz", 30, 1, {}, {}}};
  s.methods = {builtInMethod("orbslam3"), builtInMethod("aware"), builtInMethod("o3l")};
  BenchResult r;
  // orbslam3: 0.2, 0.4, 0.3 -> median 0.3; aware: 0.012, 0.010, a failed run -> median 0.011 of two
  r.cells = {cell("seq", "orbslam3", 1, stats(0.2, 0.1, 0.02)),
             cell("seq", "orbslam3", 2, stats(0.4, 0.2, 0.04)),
             cell("seq", "orbslam3", 3, stats(0.3, 0.15, 0.03)),
             cell("seq", "aware", 1, stats(0.012, 0.006, 0.01, 0.5)),
             cell("seq", "aware", 2, stats(0.010, 0.004, 0.02, 0.7, 90)),
             cell("seq", "aware", 3, nullptr),
             cell("seq", "o3l", 1, stats(0.25, 0.1, 0.01, 1.0)),
             cell("seq", "o3l", 2, stats(0.25, 0.1, 0.01, 1.0)),
             cell("seq", "o3l", 3, stats(0.25, 0.1, 0.01, 1.0))};
  const std::string md = markdownTables(s, r);
  // Accuracy overview in mm: medians with [min-max], the worst tracked share, failed runs named.
  EXPECT_NE(md.find("| seq | 300.0 [200.0-400.0] / 30.0 [20.0-40.0] | 11.0 [10.0-12.0] / 15.0 [10.0-20.0] (90 % "
                    "tracked) (1 failed) | 250.0 [250.0-250.0] / 10.0 [10.0-10.0] |"),
            std::string::npos)
      << md;
  // Table I shape: RMSE and S.D. in metres, improvement (0.3 - 0.011) / 0.3 = 96.3 %.
  EXPECT_NE(md.find("| seq | 0.3000 [0.2000-0.4000] | 0.1500 | 0.0110 [0.0100-0.0120] | 0.0050 | 96.3 % |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Table II"), std::string::npos);
  EXPECT_NEAR(improvementPercent(0.275, 0.015), 94.545, 1e-3);
  const std::string summary = summaryCsv(s, r);
  EXPECT_NE(summary.find("seq,aware,2,1,0.011,0.01,0.012,"), std::string::npos) << summary;
  const std::string cells = cellsCsv(r);
  EXPECT_EQ(std::count(cells.begin(), cells.end(), '\n'), 10) << cells;
  EXPECT_NE(cells.find("seq,aware,3,0,,,,,,,,,,,,,,,,,,,,exit status 1: error: boom"), std::string::npos) << cells;
  const Spread even = spreadOf({4, 1, std::nan(""), 2, 3});
  EXPECT_EQ(even.n, 4);
  EXPECT_DOUBLE_EQ(even.median, 2.5);
}

TEST(BenchTables, BackEndColumnsShowLoopsMapsMergesRelocalisationsAndTheWrongOnes) {
  Suite s;
  s.name = "backend";
  s.runs = 1;
  s.sequences = {SequenceSpec{"kidnap", {}, "kidnap_static", 46, 1, {}, {}},
                 SequenceSpec{"walk", {}, "walking_xyz", 20, 1, {}, {}}};
  s.methods = {builtInMethod("aware"), builtInMethod("no-loop")};
  EXPECT_EQ(s.methods[1].args, (std::vector<std::string>{"--lines", "aware", "--no-loop"}));
  auto withBackEnd = [](int closed, int candidates, int rejected, int relocalisations, int maps, int merges) {
    nlohmann::json st = stats(0.01, 0.005, 0.01);
    st["loop"] = {{"enabled", true}, {"candidates", candidates}, {"rejected", rejected}, {"loops_closed", closed}};
    st["relocalisations"] = relocalisations;
    if (maps >= 0) st["atlas"] = {{"maps", maps}, {"merges", merges}};
    return st;
  };
  BenchResult r;
  r.cells = {cell("kidnap", "aware", 1, withBackEnd(1, 7, 6, 2, 3, 2)),
             cell("kidnap", "no-loop", 1, withBackEnd(0, 0, 0, 2, -1, 0)),  // no atlas entry: '-'
             cell("walk", "aware", 1, withBackEnd(0, 4, 4, 0, 1, 0)), cell("walk", "no-loop", 1, nullptr)};
  r.cells[2].stats["atlas"] = {{"maps", 1}, {"maps_merged", 0}};  // the name the Atlas writes now
  // Judged against the ground truth: the kidnap run's loop was right and one of its two merges wrong.
  r.cells[0].stats["loop"]["false_loops"] = 0;
  r.cells[0].stats["atlas"]["wrong_merges"] = 1;
  r.cells[2].stats["loop"]["false_loops"] = 0;
  const std::string md = markdownTables(s, r);
  EXPECT_NE(md.find("## Back end: loops closed / of them false / loop candidates rejected / maps / merges / of them "
                    "wrong / relocalisations"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| kidnap | 1 / 0 / 6 / 3 / 2 / 1 / 2 | 0 / - / 0 / - / - / - / 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| walk | 0 / 0 / 4 / 1 / 0 / - / 0 | - / - / - / - / - / - / - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| all runs: sums | 1 / 0 / 10 / 4 / 2 / 1 / 2 | 0 / - / 0 / - / - / - / 2 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| sequences with a loop closed | 1 of 2 | 0 of 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sequences with a false loop or a wrong merge | 1 of 2 | 0 of 1 |"), std::string::npos) << md;
  const std::string cells = cellsCsv(r);
  EXPECT_NE(cells.find(",loops_closed,loop_candidates,loop_rejected,maps,merges,relocalisations,false_loops,"
                       "wrong_merges,error\n"),
            std::string::npos)
      << cells;
  EXPECT_NE(cells.find(",1,7,6,3,2,2,0,1,\n"), std::string::npos) << cells;
  EXPECT_NE(cells.find(",0,0,0,,,2,,,\n"), std::string::npos) << cells;
  EXPECT_NE(summaryCsv(s, r).find("loops_closed_median"), std::string::npos);
  // Without loop statistics (older runs) there is no back-end table.
  r.cells = {cell("kidnap", "aware", 1, stats(0.01, 0.005, 0.01))};
  EXPECT_EQ(markdownTables(s, r).find("## Back end"), std::string::npos);
}

TEST(BenchSuite, BackEndAndFalseLoopSuites) {
  const Suite b = builtInSuite("backend");
  std::vector<std::string> names;
  for (const auto& q : b.sequences) names.push_back(q.name);
  EXPECT_EQ(names, (std::vector<std::string>{"loop_static", "loop_walking", "loop_desk", "kidnap_static",
                                             "kidnap_walking", "lowtex_walking"}));
  ASSERT_EQ(b.methods.size(), 2u);
  EXPECT_EQ(b.methods[1].name, "no-loop");
  // Every sequence is long enough for its preset's gaps.
  for (const auto& q : b.sequences) {
    sim::SimOptions o;
    sim::applyPreset(q.sim_preset, o);
    EXPECT_NO_THROW(sim::validateKidnaps(o.kidnaps, q.seconds)) << q.name;
  }
  const Suite f = builtInSuite("false_loops");
  EXPECT_EQ(f.sequences.size() % 10, 0u);
  EXPECT_GE(f.sequences.size(), 90u);  // at least the 8 classic walking / sitting presets and lowtex_walking
  bool walking_xyz_seed10 = false;
  for (const auto& q : f.sequences) {
    EXPECT_EQ(q.seconds, 20);
    EXPECT_EQ(q.sim_preset.find("loop"), std::string::npos) << q.name;
    EXPECT_EQ(q.sim_preset.find("kidnap"), std::string::npos) << q.name;
    EXPECT_NE(q.sim_preset.find("static_static"), 0u);
    walking_xyz_seed10 |= q.name == "walking_xyz:10";
  }
  EXPECT_TRUE(walking_xyz_seed10);
  EXPECT_EQ(f.methods.size(), 1u);
}

// Trials of one rendering: each gap is a sequence of its own whose cells get --kidnap, before the method's options.
TEST(BenchSuite, KidnapTrialsCutGapsFromSharedRenderings) {
  const Suite k = builtInSuite("kidnap");
  EXPECT_GE(k.sequences.size(), 20u);
  std::set<std::string> renderings, names;
  for (const auto& q : k.sequences) {
    renderings.insert(q.renderedName());
    names.insert(q.name);
    ASSERT_EQ(q.run_args.size(), 2u) << q.name;
    EXPECT_EQ(q.run_args[0], "--kidnap");
    const auto gaps = sim::parseKidnaps(q.run_args[1]);
    ASSERT_EQ(gaps.size(), 1u);
    EXPECT_GT(gaps[0].start_s, 20.0) << "after the first full turn: the camera comes back to a mapped place";
    EXPECT_LT(gaps[0].end_s() + 2.0, q.seconds) << "frames to relocalise on after the gap";
    EXPECT_GT(std::fmod(gaps[0].duration_s, 20.0), 2.0) << "a whole turn would bring the camera back where it was";
  }
  EXPECT_EQ(renderings.size(), 3u);
  EXPECT_EQ(names.size(), k.sequences.size());
  ASSERT_EQ(k.methods.size(), 2u);
  EXPECT_EQ(k.methods[1].args, (std::vector<std::string>{"--lines", "aware", "--no-vocabulary"}));
  const auto args = cellArguments(k, "/data/seq", k.methods[0], "/out/cell", k.sequences[0].run_args);
  const auto at = std::find(args.begin(), args.end(), "--kidnap");
  ASSERT_NE(at, args.end());
  EXPECT_LT(at - args.begin(), std::find(args.begin(), args.end(), "--lines") - args.begin());
  // A suite file gives a sequence its options with args:.
  test::TempDir dir;
  const Suite f = loadSuite(dir.write("s.yaml",
                                      "sequences:\n  - sim: loop_static\n    args: [--kidnap, '24:5']\n"
                                      "methods: [aware]\n"));
  EXPECT_EQ(f.sequences[0].run_args, (std::vector<std::string>{"--kidnap", "24:5"}));
}

TEST(BenchTables, KidnapTableGivesTheRecallWithinASecondAndTheWorstError) {
  Suite s;
  s.name = "kidnap";
  s.sequences = {SequenceSpec{"a 22:7", {}, "loop_static", 40, 1, {}, {"--kidnap", "22:7"}},
                 SequenceSpec{"a 24:3", {}, "loop_static", 40, 1, {}, {"--kidnap", "24:3"}}};
  s.methods = {builtInMethod("aware"), builtInMethod("brute-force")};
  auto withGap = [](nlohmann::json relocalised, nlohmann::json error, nlohmann::json new_map) {
    nlohmann::json st = stats(0.01, 0.005, 0.01);
    st["kidnaps"] = nlohmann::json::array({{{"start_s", 22},
                                            {"duration_s", 7},
                                            {"relocalised_after_s", relocalised},
                                            {"relocalisation_error_m", error},
                                            {"new_map_after_s", new_map}}});
    return st;
  };
  BenchResult r;
  r.cells = {cell("a 22:7", "aware", 1, withGap(0.1, 0.3, nullptr)),
             cell("a 22:7", "brute-force", 1, withGap(nullptr, nullptr, 0.2)),
             cell("a 24:3", "aware", 1, withGap(1.5, 0.004, nullptr)),
             cell("a 24:3", "brute-force", 1, withGap(nullptr, nullptr, nullptr))};
  const std::string md = markdownTables(s, r);
  EXPECT_NE(md.find("| a 22:7 | 0.10 (300 mm off) | new map |"), std::string::npos) << md;
  EXPECT_NE(md.find("| a 24:3 | 1.50 | none |"), std::string::npos) << md;
  EXPECT_NE(md.find("| relocalised within 1 s, within 5 cm of the truth | 0 of 2 (0 %) | 0 of 2 (0 %) |"),
            std::string::npos)
      << md;  // 0.10 s but 300 mm off: wrong; 1.50 s: too late
  EXPECT_NE(md.find("| wrong relocalisations (more than 5 cm off) | 1 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| delay: median / max (s) | 0.80 / 1.50 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| largest error of a relocalised frame | 300 mm | - |"), std::string::npos) << md;
  r.cells = {cell("a 22:7", "aware", 1, stats(0.01, 0.005, 0.01))};
  EXPECT_EQ(markdownTables(s, r).find("## Kidnap"), std::string::npos);
}

TEST(BenchSuite, FileErrorsNameTheLineAndWhatWasExpected) {
  test::TempDir dir;
  InputError e = loadError(dir, "runs: 2\nsequences:\n  - sim: walking_xyz\n    secnds: 4\nmethods: [aware]\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(std::string(e.what()).find("unknown key 'secnds'"), std::string::npos) << e.what();
  e = loadError(dir, "sequences:\n  - sim: walking_xyz\nmethods:\n  - aware\n  - awre\n");
  EXPECT_EQ(e.line(), 5);
  EXPECT_NE(std::string(e.what()).find("orbslam3, o3l"), std::string::npos) << e.what();
  e = loadError(dir, "sequences:\n  - sim: walking_xzy\nmethods: [aware]\n");
  EXPECT_EQ(e.line(), 2);
  e = loadError(dir, "runs: 0\nsequences:\n  - sim: walking_xyz\nmethods: [aware]\n");
  EXPECT_EQ(e.line(), 1);
  e = loadError(dir, "sequences: []\nmethods: [aware]\n");
  EXPECT_NE(std::string(e.what()).find("sequences: expected a non-empty list"), std::string::npos) << e.what();
  // A good file: its own methods, relative folders from the file's place, names.
  const auto file =
      dir.write("ok/suite.yaml",
                "name: mine\nruns: 2\ndeterministic: false\nsequences:\n  - dataset: data/seq1\n"
                "  - sim: sitting_xyz\n    seconds: 3\n    seed: 12\n    scene_seed: 22\n"
                "methods:\n  - paper\n  - name: lines-always-paper\n    args: [--preset, paper, --lines, always]\n");
  const Suite s = loadSuite(file);
  EXPECT_EQ(s.name, "mine");
  EXPECT_EQ(s.runs, 2);
  EXPECT_FALSE(s.deterministic);
  ASSERT_EQ(s.sequences.size(), 2u);
  EXPECT_EQ(s.sequences[0].path, dir.path() / "ok" / "data/seq1");
  EXPECT_EQ(s.sequences[0].name, "seq1");
  EXPECT_EQ(s.sequences[1].renderedName(), "sitting_xyz_seed12_scene22_3s");
  ASSERT_EQ(s.methods.size(), 2u);
  EXPECT_EQ(s.methods[1].args, (std::vector<std::string>{"--preset", "paper", "--lines", "always"}));
}

TEST(BenchRun, CellsRunAsProcessesAndOnlyMissingOrChangedOnesRunAgain) {
  const auto& seq = test::renderedSequence("sitting_xyz", 0.4);
  test::TempDir out;
  Suite s;
  s.name = "resume";
  SequenceSpec q;
  q.name = "sitting";
  q.path = seq;
  s.sequences = {q};
  s.methods = {{"points", {"--no-dynamic", "--lines", "never"}}, {"bad", {"--lines", "sometimes"}}};
  BenchOptions o;
  o.program = ILSLAM_CLI;
  o.out_dir = out.path();
  o.jobs = 2;
  BenchResult r = runSuite(s, o);
  ASSERT_EQ(r.cells.size(), 2u);
  EXPECT_EQ(r.ran, 2u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_TRUE(r.cells[0].ok) << r.cells[0].error;
  EXPECT_GT(r.cells[0].stats.value("frames_tracked", 0), 5);
  EXPECT_FALSE(r.cells[1].ok);
  EXPECT_NE(r.cells[1].error.find("exit status 1"), std::string::npos) << r.cells[1].error;
  EXPECT_TRUE(std::filesystem::exists(out.path() / "cells" / "sitting" / "points" / "run1" / "CameraTrajectory.txt"));
  // Again: the complete cell is taken as it is, the failed one runs again.
  r = runSuite(s, o);
  EXPECT_EQ(r.reused, 1u);
  EXPECT_EQ(r.ran, 1u);
  EXPECT_TRUE(r.cells[0].reused && r.cells[0].ok);
  // A changed method, or a changed suite setting, is a different cell: it runs again.
  s.methods[0].args.push_back("--no-epipolar");
  s.methods.pop_back();
  r = runSuite(s, o);
  EXPECT_EQ(r.reused, 0u);
  EXPECT_EQ(r.ran, 1u);
  s.max_frames = 5;
  r = runSuite(s, o);
  EXPECT_EQ(r.ran, 1u);
  EXPECT_EQ(r.cells[0].stats.value("frames", 0), 5);
}

TEST(BenchRun, ASequenceFromAnOlderGeneratorIsRenderedAgain) {
  // The bench keeps rendered sequences by name; one that an older generator rendered (meta.json's
  // generator_version) must not be taken for what today's sim renders.
  test::TempDir data, out;
  Suite s;
  s.name = "regenerate";
  SequenceSpec q;
  q.name = "static";
  q.sim_preset = "static_xyz";
  q.seconds = 0.2;
  s.sequences = {q};
  s.methods = {{"points", {"--no-dynamic", "--lines", "never"}}};
  s.max_frames = 2;
  BenchOptions o;
  o.program = ILSLAM_CLI;
  o.data_dir = data.path();
  o.out_dir = out.path();
  o.shared_dir = test::sharedDir();
  const std::filesystem::path seq = data.path() / q.renderedName();
  auto version = [&] {
    std::ifstream in(seq / "meta.json");
    return nlohmann::json::parse(in).value("generator_version", 0);
  };
  runSuite(s, o);
  ASSERT_EQ(version(), sim::kGeneratorVersion);
  std::ofstream(seq / "marker") << "rendered by the first run\n";
  runSuite(s, o);
  EXPECT_TRUE(std::filesystem::exists(seq / "marker")) << "a current sequence was rendered again";
  nlohmann::json meta;
  {
    std::ifstream in(seq / "meta.json");
    meta = nlohmann::json::parse(in);
  }
  meta["generator_version"] = sim::kGeneratorVersion - 1;
  std::ofstream(seq / "meta.json") << meta.dump();
  runSuite(s, o);
  EXPECT_FALSE(std::filesystem::exists(seq / "marker")) << "an older generator's sequence was kept";
  EXPECT_EQ(version(), sim::kGeneratorVersion);
}

TEST(BenchRun, AMethodWithTheDetectorButNoModelStopsTheBenchBeforeAnyCellRuns) {
  const auto& seq = test::renderedSequence("sitting_xyz", 0.4);
  test::TempDir shared, out;  // a shared folder without models/
  const std::string bench = "ILSLAM_SHARED_DIR=" + shared.path().string() + " " + ILSLAM_CLI + " bench --dataset " +
                            seq.string() + " --max-frames 3 --out " + out.path().string() + " --methods ";
  std::string log;
  EXPECT_EQ(test::runCommand(bench + "orbslam3,aware", log, true), 1) << log;
  EXPECT_NE(log.find("error: "), std::string::npos) << log;
  EXPECT_NE(log.find("'aware'"), std::string::npos) << log;
  EXPECT_NE(log.find((shared.path() / "models" / "yolov8n_deq_fp32_320.onnx").string()), std::string::npos) << log;
  EXPECT_NE(log.find("--model"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(out.path() / "cells")) << "a cell ran:\n" << log;
  // Without dynamic removal, or with the detections from a file, no model is needed.
  ASSERT_EQ(test::runCommand(bench + "orbslam3,oracle", log, true), 0) << log;
  std::map<std::string, std::string> detector;  // method: stats.json dynamic.detector
  for (const auto& e : std::filesystem::recursive_directory_iterator(out.path() / "cells"))
    if (e.path().filename() == "stats.json")
      detector[e.path().parent_path().parent_path().filename().string()] =
          nlohmann::json::parse(test::readFile(e.path()))["dynamic"].value("detector", "");
  EXPECT_EQ(detector, (std::map<std::string, std::string>{{"oracle", "file"}, {"orbslam3", "none"}}));
}
