#include "report/report_data.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "eval/ate.hpp"
#include "eval/bonn_groundtruth.hpp"
#include "eval/rpe.hpp"
#include "ilslam/system.hpp"
#include "io/errors.hpp"
#include "io/trajectory_io.hpp"
#include "report/ply.hpp"
#include "report/run_outputs.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Rounded for the page: shortest round-trip printing then keeps the JSON (and the HTML) small.
double rounded(double v, double unit) { return std::isfinite(v) ? std::round(v / unit) * unit : 0.0; }

std::string base64(const std::vector<uchar>& data) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const unsigned v =
        (data[i] << 16) | (i + 1 < data.size() ? data[i + 1] << 8 : 0) | (i + 2 < data.size() ? data[i + 2] : 0);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < data.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? t[v & 63] : '=';
  }
  return out;
}

json readFramesCsv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line) || line != FrameLog::header())
    throw InputError(file, 1, std::string("expected the header '") + FrameLog::header() + "'");
  std::vector<std::string> names;
  {
    std::istringstream s(line);
    for (std::string f; std::getline(s, f, ',');) names.push_back(f);
  }
  json cols = json::object();
  for (const auto& n : names) cols[n] = json::array();
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::istringstream s(line);
    std::size_t k = 0;
    for (std::string f; std::getline(s, f, ','); ++k) {
      if (k >= names.size()) throw InputError(file, line_no, fmt::format("expected {} fields", names.size()));
      const std::string& n = names[k];
      if (n == "state" || n == "mode") {
        cols[n].push_back(f);
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end) throw InputError(file, line_no, "expected a number for '" + n + "', got '" + f + "'");
      cols[n].push_back(n == "timestamp" ? v : rounded(v, n.ends_with("_ms") ? 0.01 : 0.0001));
    }
    if (k != names.size()) throw InputError(file, line_no, fmt::format("expected {} fields, got {}", names.size(), k));
  }
  return cols;
}

json readModes(const fs::path& file) {
  json m{{"t", json::array()}, {"q", json::array()}, {"mode", json::array()}};
  std::ifstream in(file);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t, q;
    std::string mode;
    if (!(s >> t >> q >> mode)) throw InputError(file, line_no, "expected 'timestamp Q mode'");
    m["t"].push_back(t), m["q"].push_back(rounded(q, 0.0001)), m["mode"].push_back(mode);
  }
  return m;
}

json xyz(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& stamps) {
  json j{{"t", stamps}, {"x", json::array()}, {"y", json::array()}, {"z", json::array()}};
  for (const auto& p : points)
    j["x"].push_back(rounded(p.x(), 1e-4)), j["y"].push_back(rounded(p.y(), 1e-4)),
        j["z"].push_back(rounded(p.z(), 1e-4));
  return j;
}

json flatPositions(const Trajectory& t, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity(),
                   const Eigen::Vector3d& tr = Eigen::Vector3d::Zero(), double scale = 1) {
  json a = json::array();
  for (const auto& p : t) {
    const Eigen::Vector3d q = scale * (R * p.translation) + tr;
    a.push_back(rounded(q.x(), 1e-4)), a.push_back(rounded(q.y(), 1e-4)), a.push_back(rounded(q.z(), 1e-4));
  }
  return a;
}

// The map of OUT/map.ply, split back into points, lines and keyframes by the counts its comments record.
json readMap(const fs::path& file, const Trajectory& keyframes, const ReportDataOptions& o) {
  const PlyCloud c = readPly(file);
  const long long n_points = plyCommentValue(c, "map_points"), n_lines = plyCommentValue(c, "map_lines"),
                  n_kf = plyCommentValue(c, "keyframes");
  if (n_points < 0 || n_lines < 0 || n_kf < 0 ||
      static_cast<long long>(c.vertices.size()) != n_points + 2 * n_lines + n_kf)
    throw InputError(file, 0,
                     "expected comments 'map_points N', 'map_lines L', 'keyframes K' with N + 2L + K vertices");
  json m;
  const std::size_t stride =
      std::max<std::size_t>(1, (n_points + o.max_points - 1) / std::max<std::size_t>(1, o.max_points));
  json pts = json::array();
  std::string colours;
  for (long long i = 0; i < n_points; i += static_cast<long long>(stride)) {
    const auto& v = c.vertices[i];
    pts.push_back(rounded(v.x, 1e-3)), pts.push_back(rounded(v.y, 1e-3)), pts.push_back(rounded(v.z, 1e-3));
    colours += fmt::format("{:02x}{:02x}{:02x}", v.red, v.green, v.blue);
  }
  m["points"] = pts;
  m["colours"] = colours;
  m["points_total"] = n_points;
  m["points_shown"] = pts.size() / 3;
  json lines = json::array();
  for (long long i = 0; i < 2 * n_lines; ++i) {
    const auto& v = c.vertices[n_points + i];
    lines.push_back(rounded(v.x, 1e-3)), lines.push_back(rounded(v.y, 1e-3)), lines.push_back(rounded(v.z, 1e-3));
  }
  m["lines"] = lines;
  json kfs = json::array();  // x y z qx qy qz qw (camera-to-world)
  for (const auto& k : keyframes) {
    const Eigen::Quaterniond q = k.rotation.normalized();
    kfs.push_back({rounded(k.translation.x(), 1e-4), rounded(k.translation.y(), 1e-4), rounded(k.translation.z(), 1e-4),
                   rounded(q.x(), 1e-5), rounded(q.y(), 1e-5), rounded(q.z(), 1e-5), rounded(q.w(), 1e-5)});
  }
  m["keyframes"] = kfs;
  return m;
}

json readFramePictures(const fs::path& dir, const ReportDataOptions& o) {
  json pics = json::array();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return pics;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  // Evenly spread over the run, and at least one of each mode where both occur.
  std::vector<fs::path> chosen;
  const std::size_t n = std::min(o.max_frames, files.size());
  for (std::size_t i = 0; i < n; ++i) chosen.push_back(files[n > 1 ? i * (files.size() - 1) / (n - 1) : 0]);
  for (const char* mode : {"_point.png", "_point_line.png"}) {
    const auto has = [&](const std::vector<fs::path>& v) {
      return std::any_of(v.begin(), v.end(), [&](const fs::path& p) { return p.filename().string().ends_with(mode); });
    };
    if (!chosen.empty() && !has(chosen) && has(files))
      chosen.back() = *std::find_if(files.begin(), files.end(),
                                    [&](const fs::path& p) { return p.filename().string().ends_with(mode); });
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  for (const auto& f : chosen) {
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw InputError(f, 0, "cannot read the frame picture");
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    const std::string name = f.stem().string();
    pics.push_back({{"name", name},
                    {"mode", name.ends_with("_point_line") ? "point_line" : "point"},
                    {"src", "data:image/jpeg;base64," + base64(jpeg)}});
  }
  return pics;
}

}  // namespace

json loadRunForReport(const fs::path& run_dir, const ReportDataOptions& o) {
  const fs::path stats_file = run_dir / "stats.json";
  std::error_code ec;
  if (!fs::is_regular_file(stats_file, ec))
    throw InputError(stats_file, 0, "missing: expected the output folder of `ilslam run`");
  json stats = json::parse(std::ifstream(stats_file), nullptr, false);
  if (stats.is_discarded() || !stats.is_object()) throw InputError(stats_file, 0, "expected a JSON object");
  json run;
  run["name"] = fs::absolute(run_dir).lexically_normal().filename().string();
  if (run["name"].get<std::string>().empty())
    run["name"] = fs::absolute(run_dir).lexically_normal().parent_path().filename().string();
  run["dir"] = run_dir.string();
  run["stats"] = stats;
  run["threshold"] = stats.contains("lines") ? stats["lines"].value("threshold", 0.0) : 0.0;
  if (fs::is_regular_file(run_dir / "frames.csv", ec)) run["frames"] = readFramesCsv(run_dir / "frames.csv");
  else spdlog::warn("{}: no frames.csv (a run before the report existed?): no per-frame plots", run_dir.string());
  if (fs::is_regular_file(run_dir / "modes.txt", ec)) run["modes"] = readModes(run_dir / "modes.txt");
  if (fs::is_regular_file(run_dir / "settings.yaml", ec)) {
    const PinholeCamera cam = SystemSettings::load(run_dir / "settings.yaml").camera;
    run["camera"] = {{"fx", cam.fx}, {"fy", cam.fy},       {"cx", cam.cx},
                     {"cy", cam.cy}, {"width", cam.width}, {"height", cam.height}};
  }
  const Trajectory est = readTrajectory(run_dir / "CameraTrajectory.txt");
  Trajectory keyframes;
  if (fs::is_regular_file(run_dir / "KeyFrameTrajectory.txt", ec))
    keyframes = readTrajectory(run_dir / "KeyFrameTrajectory.txt");
  json traj;
  traj["estimate_map"] = flatPositions(est);  // in the map's frame, for the 3D view
  traj["estimate_t"] = json::array();
  for (const auto& p : est) traj["estimate_t"].push_back(p.timestamp);
  const fs::path gt_file = run_dir / "groundtruth.txt";
  if (fs::is_regular_file(gt_file, ec) && est.size() >= 3) {
    Trajectory gt = readTrajectory(gt_file);
    // A Bonn RGB-D Dynamic run: the copy holds marker poses, which the run turned into camera poses (stats.json).
    if (stats.contains("ground_truth") && stats["ground_truth"].value("converted_to_camera", false))
      gt = bonnGroundTruthToCamera(gt);
    try {
      const AteResult ate = computeAte(gt, est);  // the run's own evaluation: same association and alignment
      traj["gt"] = xyz(ate.gt, ate.stamps);
      traj["aligned"] = xyz(ate.aligned, ate.stamps);
      json errs = json::array();
      for (double e : ate.errors) errs.push_back(rounded(e, 1e-5));
      run["ate"] = {{"t", ate.stamps}, {"error", errs}, {"rmse", ate.stats.rmse}, {"pairs", ate.stats.count}};
      // The ground truth in the map's frame (the inverse of the alignment), for the 3D view.
      const Alignment& a = ate.alignment;
      const Eigen::Matrix3d Rt = a.rotation.transpose();
      traj["gt_map"] = flatPositions(gt, Rt / a.scale, -(Rt * a.translation) / a.scale);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("{}: no ATE ({})", run_dir.string(), e.what());
    }
    try {
      const RpeResult rpe = computeRpe(gt, est);
      json t = json::array(), tr = json::array(), rot = json::array();
      for (const auto& p : rpe.pairs)
        t.push_back(p.est_stamp1), tr.push_back(rounded(p.translation, 1e-5)),
            rot.push_back(rounded(p.rotation * 180 / M_PI, 1e-4));
      run["rpe"] = {{"t", t}, {"translation", tr}, {"rotation_deg", rot}, {"trans_rmse", rpe.translation.rmse}};
    } catch (const std::invalid_argument& e) {
      spdlog::warn("{}: no RPE ({})", run_dir.string(), e.what());
    }
  }
  run["trajectory"] = traj;
  if (fs::is_regular_file(run_dir / "map.ply", ec)) run["map"] = readMap(run_dir / "map.ply", keyframes, o);
  else spdlog::warn("{}: no map.ply: no 3D map", run_dir.string());
  run["pictures"] = readFramePictures(run_dir / "frames", o);
  return run;
}

}  // namespace ilslam::cli
