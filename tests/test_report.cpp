// The run's extra outputs (frames.csv, the PLY map and dense cloud, masks) and the HTML report, as a user gets
// them: through the `ilslam` program on a short synthetic sequence, the page opened in headless Chromium.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "helpers/temp_dir.hpp"
#include "io/errors.hpp"
#include "report/ply.hpp"
#include "report/run_outputs.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

std::string program() { return std::string(ILSLAM_CLI); }
fs::path jsDir() { return fs::path(ILSLAM_SOURCE_DIR) / ".deps/js/node_modules"; }

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A 2 s walking sequence with its oracle boxes (no detector: fast and the same on every machine). Rendered once per
// build folder and shared by the tests of this file (each runs in its own process, possibly at the same time: the
// sequence is rendered aside and renamed into place, and a loser of that race uses the winner's).
fs::path renderWalking(const test::TempDir& dir) {
  const fs::path cache = fs::path(ILSLAM_CLI).parent_path().parent_path() / "test_cache" / "report_walking_xyz_2s";
  if (fs::exists(cache / "meta.json")) return cache;
  std::error_code ec;
  fs::create_directories(cache.parent_path(), ec);
  // Beside the cache (same file system, so the rename is atomic), named after this test's unique folder.
  const fs::path seq = ec ? dir.path() / "seq" : cache.parent_path() / ("rendering_" + dir.path().filename().string());
  std::string out;
  EXPECT_EQ(test::runCommand(program() + " sim --preset walking_xyz --seconds 2 --out " + seq.string(), out, true), 0)
      << out;
  if (seq.parent_path() == dir.path()) return seq;
  fs::rename(seq, cache, ec);
  if (!ec) return cache;
  if (!fs::exists(cache / "meta.json")) return seq;  // left beside the cache; the next run renders again
  fs::remove_all(seq, ec);                           // another test was first
  return cache;
}

std::string runArgs(const fs::path& seq, const fs::path& res) {
  return program() + " run --dataset " + seq.string() + " --out " + res.string() + " --deterministic --detections " +
         (seq / "detections.txt").string();
}

}  // namespace

TEST(Ply, RoundTripAndStrictReading) {
  test::TempDir dir;
  cli::PlyCloud c;
  c.comments = {"map_points 2", "map_lines 1"};
  c.vertices = {{0, 1, 2, 10, 20, 30}, {3, 4, 5, 40, 50, 60}, {6, 7, 8, 1, 2, 3}, {9, 10, 11, 4, 5, 6}};
  c.edges = {{2, 3}};
  const fs::path p = dir.path() / "a.ply";
  cli::writePly(p, c, true);
  const cli::PlyCloud r = cli::readPly(p);
  ASSERT_EQ(r.vertices.size(), 4u);
  ASSERT_EQ(r.edges.size(), 1u);
  EXPECT_EQ(r.vertices[1].y, 4.0f);
  EXPECT_EQ(r.vertices[3].blue, 6);
  EXPECT_EQ(r.edges[0].vertex2, 3);
  EXPECT_EQ(cli::plyCommentValue(r, "map_lines"), 1);
  EXPECT_EQ(cli::plyCommentValue(r, "keyframes"), -1);

  const std::string bytes = readText(p);
  auto expectRejected = [&](const std::string& text, const std::string& why) {
    const fs::path bad = dir.write("bad.ply", text);
    EXPECT_THROW(cli::readPly(bad), InputError) << why;
  };
  expectRejected(bytes.substr(0, bytes.size() - 1), "a body one byte short");
  expectRejected(bytes + "x", "a byte after the declared elements");
  std::string wrong_type = bytes;
  wrong_type.replace(wrong_type.find("property float y"), 16, "property double y");
  expectRejected(wrong_type, "a property type we do not write");
  std::string big_edge = bytes;
  const std::int32_t nine = 9;
  std::memcpy(big_edge.data() + big_edge.size() - 4, &nine, 4);
  expectRejected(big_edge, "an edge to a vertex that does not exist");
  expectRejected("ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n", "big-endian");
  // ASCII, as other tools write it.
  const fs::path ascii = dir.write("ascii.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                   "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                                   "end_header\n0 0 1 255 0 0\n1.5 2 3 0 255 0\n");
  const cli::PlyCloud a = cli::readPly(ascii);
  ASSERT_EQ(a.vertices.size(), 2u);
  EXPECT_EQ(a.vertices[1].x, 1.5f);
  EXPECT_FALSE(a.has_edge_element);
  expectRejected(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n0 0 1 255 0 0\n",
      "an ASCII body with a missing vertex");
}

TEST(ReportOutputs, RunWritesFramesMapDenseCloudAndMasksThatMatchStats) {
  test::TempDir dir;
  const fs::path seq = renderWalking(dir);
  const fs::path res = dir.path() / "res", map = dir.path() / "export" / "map.ply", dense = dir.path() / "dense.ply";
  fs::create_directories(map.parent_path());
  std::string out;
  ASSERT_EQ(test::runCommand(runArgs(seq, res) + " --export-map " + map.string() + " --export-dense " + dense.string() +
                                 " --save-masks",
                             out, true),
            0)
      << out;
  const auto stats = readJson(res / "stats.json");
  const long long points = stats["map_points"], lines = stats["lines"]["map_lines"], keyframes = stats["keyframes"];
  ASSERT_GT(points, 500);
  ASSERT_GT(keyframes, 1);

  // The map: counts as stats.json, vertices = points + 2 x lines + keyframes, edges = the lines' endpoint pairs.
  const cli::PlyCloud m = cli::readPly(map);
  EXPECT_EQ(cli::plyCommentValue(m, "map_points"), points);
  EXPECT_EQ(cli::plyCommentValue(m, "map_lines"), lines);
  EXPECT_EQ(cli::plyCommentValue(m, "keyframes"), keyframes);
  ASSERT_EQ(static_cast<long long>(m.vertices.size()), points + 2 * lines + keyframes);
  ASSERT_EQ(static_cast<long long>(m.edges.size()), lines);
  EXPECT_TRUE(m.has_edge_element);
  for (long long i = 0; i < lines; ++i) {
    EXPECT_EQ(m.edges[i].vertex1, points + 2 * i);
    EXPECT_EQ(m.edges[i].vertex2, points + 2 * i + 1);
  }
  EXPECT_EQ(readText(map), readText(res / "map.ply")) << "--export-map and OUT/map.ply differ";
  // Colours come from the images: many distinct ones, not the grey of a point without colour.
  std::set<std::tuple<int, int, int>> colours;
  int grey = 0;
  for (long long i = 0; i < points; ++i) {
    const auto& v = m.vertices[i];
    colours.insert({v.red, v.green, v.blue});
    grey += v.red == 128 && v.green == 128 && v.blue == 128;
  }
  EXPECT_GT(colours.size(), 100u);
  EXPECT_LT(grey, points / 20);

  // The dense cloud: many points, at most one per 1 cm voxel, from every keyframe, no edges.
  const cli::PlyCloud d = cli::readPly(dense);
  EXPECT_FALSE(d.has_edge_element);
  EXPECT_EQ(cli::plyCommentValue(d, "keyframes"), keyframes);
  EXPECT_EQ(cli::plyCommentValue(d, "voxel_mm"), 10);
  ASSERT_GT(d.vertices.size(), 10 * static_cast<std::size_t>(points));
  std::set<std::tuple<long, long, long>> voxels;
  for (const auto& v : d.vertices)
    voxels.insert({std::lround(std::floor(v.x / 0.01)), std::lround(std::floor(v.y / 0.01)),
                   std::lround(std::floor(v.z / 0.01))});
  // A voxel's mean lies inside it; rounding to float can move it over a face only rarely.
  EXPECT_GT(voxels.size(), d.vertices.size() * 99 / 100);

  // frames.csv: the header and one row per frame.
  std::ifstream csv(res / "frames.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, cli::FrameLog::header());
  int rows = 0, lost_or_ok = 0;
  while (std::getline(csv, line)) {
    ++rows;
    lost_or_ok += line.find(",ok,") != std::string::npos || line.find(",lost,") != std::string::npos;
  }
  EXPECT_EQ(rows, stats["frames"].get<int>());
  EXPECT_GE(lost_or_ok, stats["frames_tracked"].get<int>());

  // Masks: one per frame, named like the rgb image, some with people in them.
  int masks = 0, with_people = 0;
  for (const auto& e : fs::directory_iterator(res / "masks")) {
    ++masks;
    EXPECT_TRUE(fs::exists(seq / "rgb" / e.path().filename())) << e.path();
    with_people += readText(e.path()).size() > 2000;  // an all-black 640x480 PNG is a few hundred bytes
  }
  EXPECT_EQ(masks, stats["frames"].get<int>());
  EXPECT_GT(with_people, masks / 2);
}

TEST(ReportCli, MissingJavaScriptLibrariesOrRunFilesAreClearErrors) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "empty");
  std::string out;
  EXPECT_EQ(test::runCommand("ILSLAM_JS_DIR=" + (dir.path() / "nowhere").string() + " " + program() + " report " +
                                 (dir.path() / "empty").string(),
                             out, true),
            1);
  EXPECT_NE(out.find("error: "), std::string::npos) << out;
  EXPECT_NE(out.find("three.core.js"), std::string::npos) << out;
  EXPECT_NE(out.find("scripts/setup.sh"), std::string::npos) << out;
  if (!fs::exists(jsDir() / "three/build/three.core.js")) GTEST_SKIP() << "JavaScript libraries not installed";
  EXPECT_EQ(test::runCommand(program() + " report " + (dir.path() / "empty").string(), out, true), 1);
  EXPECT_NE(out.find("stats.json: missing"), std::string::npos) << out;
}

// The page in a real browser: no JavaScript error, a drawn 3D view, every plot inked, frames shown; for one run
// (`run --report`) and for a comparison of two (`report A B`). Saves a screenshot when ILSLAM_REPORT_SCREENSHOT is set.
TEST(ReportBrowser, PageOpensWithoutErrorsAndDrawsMapPlotsAndFrames) {
  if (!fs::exists("/usr/bin/chromium")) GTEST_SKIP() << "chromium not installed (scripts/setup.sh installs it)";
  if (!fs::exists(jsDir() / "playwright-core") || !fs::exists(jsDir() / "three"))
    GTEST_SKIP() << "JavaScript libraries not installed (scripts/setup.sh installs them into .deps/js)";
  std::string out;
  if (test::runCommand("node --version", out) != 0) GTEST_SKIP() << "node not installed";
  test::TempDir dir;
  const fs::path seq = renderWalking(dir);
  const fs::path aware = dir.path() / "aware", never = dir.path() / "never", compare = dir.path() / "compare.html";
  ASSERT_EQ(test::runCommand(runArgs(seq, aware) + " --save-frames 15 --report", out, true), 0) << out;
  ASSERT_EQ(test::runCommand(runArgs(seq, never) + " --lines never", out, true), 0) << out;
  ASSERT_EQ(
      test::runCommand(program() + " report " + aware.string() + " " + never.string() + " --out " + compare.string(),
                       out, true),
      0)
      << out;
  const char* shot_env = std::getenv("ILSLAM_REPORT_SCREENSHOT");
  for (const auto& [page, runs] : {std::pair{aware / "report.html", 1}, std::pair{compare, 2}}) {
    ASSERT_TRUE(fs::exists(page));
    EXPECT_LT(fs::file_size(page), 10u << 20) << page;
    const std::string shot = shot_env && runs == 1 ? std::string(" --screenshot ") + shot_env : "";
    ASSERT_EQ(test::runCommand("ILSLAM_JS_DIR=" + jsDir().string() + " node " + ILSLAM_SOURCE_DIR +
                                   "/tests/report/check_report.cjs " + page.string() + shot,
                               out, true),
              0)
        << out;
    const auto j = nlohmann::json::parse(out.substr(out.find('{')));
    SCOPED_TRACE(page.string() + ": " + out);
    EXPECT_TRUE(j["ready"].get<bool>());
    EXPECT_TRUE(j["consoleErrors"].empty());
    EXPECT_TRUE(j["pageErrors"].empty());
    // The 3D view: map points, lines, frustums and trajectories cover part of the canvas.
    const double view_share = j["view3d"]["inked"].get<double>() / std::max(1.0, j["view3d"]["pixels"].get<double>());
    EXPECT_GT(view_share, 0.01);
    // ATE, RPE, Q, then time and removal per run: each plot draws something besides its white background.
    EXPECT_EQ(j["plots"].size(), static_cast<std::size_t>(3 + 2 * runs));
    for (const auto& p : j["plots"]) EXPECT_GT(p["inked"].get<int>(), 2000) << p["title"];
    for (const auto& v : j["trajectoryViews"]) EXPECT_GT(v["inked"].get<int>(), 2000);
    if (runs == 1) {
      EXPECT_GE(j["frames"].get<int>(), 2);
    }
    std::printf("%s: %.2f MB, drawn %.0f ms after navigation (%d ms to ready from the test)\n", page.filename().c_str(),
                fs::file_size(page) / 1e6, j["openMs"].get<double>(), j["loadMs"].get<int>());
  }
}
