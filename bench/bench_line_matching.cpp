// Line descriptors compared on a sequence with ground truth: our (length, angle, response) distance against
// OpenCV contrib's LBD (line_descriptor module), both matching LSD segments of frame k to frame k + GAP inside the
// same window with the same ratio test. A match is correct when the first line, lifted to 3D with its depth and
// moved by the true relative pose, projects within 3 px of the second line (both endpoints) at under 5 degrees.
// Also the cost of LSD at full and half resolution.
// Usage: build/bin/bench_line_matching SEQUENCE_DIR [GAP=3] [PAIRS=100]
#include <opencv2/imgproc.hpp>
#include <opencv2/line_descriptor.hpp>

#include <chrono>
#include <cstdio>

#include "feature/line_extractor.hpp"
#include "ilslam/pose.hpp"
#include "io/trajectory_io.hpp"
#include "io/tum_dataset.hpp"
#include "match/line_matcher.hpp"

using namespace ilslam;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// LBD descriptors of our segments (as KeyLines at octave 0 of the full-resolution image).
cv::Mat lbdDescriptors(const cv::Mat& gray, const std::vector<LineFeature>& lines) {
  std::vector<cv::line_descriptor::KeyLine> kls;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    cv::line_descriptor::KeyLine kl;
    kl.startPointX = kl.sPointInOctaveX = lines[i].s.x;
    kl.startPointY = kl.sPointInOctaveY = lines[i].s.y;
    kl.endPointX = kl.ePointInOctaveX = lines[i].e.x;
    kl.endPointY = kl.ePointInOctaveY = lines[i].e.y;
    kl.lineLength = lines[i].length;
    kl.angle = lines[i].angle;
    kl.octave = 0;
    kl.class_id = static_cast<int>(i);
    kl.pt = 0.5f * (lines[i].s + lines[i].e);
    kl.response = lines[i].length / std::max(gray.cols, gray.rows);
    kl.size = lines[i].length;
    kl.numOfPixels = static_cast<int>(lines[i].length);
    kls.push_back(kl);
  }
  cv::Mat desc;
  auto bd = cv::line_descriptor::BinaryDescriptor::createBinaryDescriptor();
  bd->compute(gray, kls, desc);
  // compute() may drop lines; keep rows aligned with our lines (a dropped line gets an all-zero row).
  cv::Mat aligned(static_cast<int>(lines.size()), 32, CV_8U, cv::Scalar(0));
  for (int r = 0; r < desc.rows && r < static_cast<int>(kls.size()); ++r)
    desc.row(r).copyTo(aligned.row(kls[r].class_id));
  return aligned;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SEQUENCE_DIR [GAP=3] [PAIRS=100]\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const int gap = argc > 2 ? std::atoi(argv[2]) : 3, pairs = argc > 3 ? std::atoi(argv[3]) : 100;
  const TumDataset ds = TumDataset::open(dir);
  const Trajectory gt = readTrajectory(dir / "groundtruth.txt");
  PinholeCamera cam = tumCameraPreset("fr3");
  cam.distortion = {0, 0, 0, 0, 0};
  LineSettings ls;
  LineExtractor half(ls, cam);
  LineSettings full_settings = ls;
  full_settings.half_resolution = false;
  LineExtractor full(full_settings, cam);
  auto poseAt = [&](double t) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < gt.size(); ++i)
      if (std::abs(gt[i].timestamp - t) < std::abs(gt[best].timestamp - t)) best = i;
    return gt[best].isometry();  // camera-to-world
  };
  struct Tally {
    std::size_t matches = 0, correct = 0, checkable = 0;
    double ms = 0;
  } ours, lbd;
  double lsd_full_ms = 0, lsd_half_ms = 0;
  std::size_t lines_full = 0, lines_half = 0, n_pairs = 0;
  const std::size_t step = std::max<std::size_t>(1, (ds.size() - gap) / pairs);
  for (std::size_t i = 0; i + gap < ds.size() && n_pairs < static_cast<std::size_t>(pairs); i += step, ++n_pairs) {
    const RgbdFrame a = ds.load(i), b = ds.load(i + gap);
    cv::Mat ga, gb;
    cv::cvtColor(a.rgb, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b.rgb, gb, cv::COLOR_BGR2GRAY);
    auto t0 = std::chrono::steady_clock::now();
    const auto fa = full.extract(ga);
    lsd_full_ms += msSince(t0);
    lines_full += fa.size();
    t0 = std::chrono::steady_clock::now();
    auto la = half.extract(ga);
    lsd_half_ms += msSince(t0);
    lines_half += la.size();
    auto lb = half.extract(gb);
    for (auto& l : la) half.attachDepth(l, a.depth);
    const Eigen::Isometry3d T_ba = poseAt(b.timestamp).inverse() * poseAt(a.timestamp);
    auto score = [&](const std::vector<int>& m, Tally& t) {
      for (std::size_t k = 0; k < m.size(); ++k) {
        if (m[k] < 0) continue;
        ++t.matches;
        if (!la[k].has_3d) continue;
        ++t.checkable;
        const Eigen::Vector2d ps = cam.project(T_ba * la[k].Pc_s), pe = cam.project(T_ba * la[k].Pc_e);
        const LineFeature& o = lb[m[k]];
        const cv::Point2f s(static_cast<float>(ps.x()), static_cast<float>(ps.y())),
            e(static_cast<float>(pe.x()), static_cast<float>(pe.y()));
        const double ang = angleDifference(std::atan2(e.y - s.y, e.x - s.x), o.angle);
        t.correct += distanceToLine(s, o.s, o.e) < 3.0 && distanceToLine(e, o.s, o.e) < 3.0 && ang < 5.0 * CV_PI / 180;
      }
    };
    const double window = 60.0;  // no pose prediction here: a window around the same place
    t0 = std::chrono::steady_clock::now();
    score(matchLinesInWindow(la, lb, ls, window), ours);
    ours.ms += msSince(t0);
    t0 = std::chrono::steady_clock::now();
    const cv::Mat da = lbdDescriptors(ga, la), db = lbdDescriptors(gb, lb);
    score(matchLinesInWindow(la, lb, ls, window, &da, &db), lbd);
    lbd.ms += msSince(t0);
  }
  const double n = std::max<std::size_t>(1, n_pairs);
  std::printf("%s: %zu frame pairs %d frames apart\n", dir.filename().c_str(), n_pairs, gap);
  std::printf("LSD full resolution %.1f ms, %.0f lines >= %.0f px; half resolution %.1f ms, %.0f lines (per frame)\n",
              lsd_full_ms / n, lines_full / n, ls.min_length_px, lsd_half_ms / n, lines_half / n);
  for (const auto& [name, t] :
       {std::pair<const char*, Tally>{"ours (length, angle, response)", ours}, {"LBD (OpenCV contrib)", lbd}})
    std::printf("%-32s %.1f matches per pair, precision %.1f %% (%zu of %zu checkable), %.2f ms per pair\n", name,
                t.matches / n, t.checkable ? 100.0 * t.correct / t.checkable : 0.0, t.correct, t.checkable, t.ms / n);
  return 0;
}
