// Relocalisation by bag of words against the brute-force fallback (40 keyframes), on one sequence: the system maps the
// whole sequence, then, for every STEP-th frame, loses track (one black frame) and is shown that frame, so that the
// camera reappears somewhere in the mapped area; if it does not relocalise, the next two frames are tried.
// Reports how many queries relocalise on the first frame and within three, the tracking time of relocalisation
// attempts (failed ones: relocalisation alone; successful ones include the local-map tracking), and how far the
// relocalised pose is from the pose the same frame had while mapping. Deterministic mode, one thread.
// Usage: build/bin/bench_relocalisation SEQUENCE_DIR VOCABULARY|none [STEP=10]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "ilslam/system.hpp"
#include "io/tum_dataset.hpp"

using namespace ilslam;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double maxOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SEQUENCE_DIR VOCABULARY|none [STEP=10]\n", argv[0]);
    return 2;
  }
  const std::string vocabulary = argv[2];
  const std::size_t step = argc > 3 ? static_cast<std::size_t>(std::atoi(argv[3])) : 10;
  try {
    const auto ds = TumDataset::open(argv[1]);
    SystemSettings settings;
    settings.deterministic = true;
    if (vocabulary != "none") settings.vocabulary = vocabulary;
    System system(settings);
    std::map<std::size_t, Eigen::Isometry3d> mapped;  // frame -> T_wc while mapping
    double t = 0;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp);
      if (out.state == TrackingState::Ok) mapped[i] = out.T_wc;
      t = f.timestamp;
    }
    const std::size_t keyframes = system.stats().keyframes;
    int queries = 0, first = 0, within_three = 0;
    std::vector<double> failed_ms, success_ms, error_mm;
    for (std::size_t q = 0; q + 2 < ds.size(); q += step) {
      if (!mapped.count(q)) continue;
      ++queries;
      const RgbdFrame black_source = ds.load(q);
      system.track(cv::Mat(black_source.rgb.size(), CV_8UC3, cv::Scalar(0)), black_source.depth, t += 0.033);
      for (std::size_t k = 0; k < 3; ++k) {
        const RgbdFrame f = ds.load(q + k);
        const TrackOutput out = system.track(f.rgb, f.depth, t += 0.033);
        if (out.state != TrackingState::Ok) {
          failed_ms.push_back(out.tracking_ms);
          continue;
        }
        success_ms.push_back(out.tracking_ms);
        first += k == 0;
        ++within_three;
        if (mapped.count(q + k))
          error_mm.push_back(1000 * (out.T_wc.translation() - mapped[q + k].translation()).norm());
        break;
      }
    }
    system.shutdown();
    // | method | keyframes | queries | relocalised on the first frame | within 3 frames | failed attempt ms (median,
    // max) | successful frame ms (median) | position error vs mapping, mm (median, max) |
    std::printf("| %s | %zu | %d | %d (%.0f %%) | %d (%.0f %%) | %.1f, %.1f | %.1f | %.1f, %.1f |\n",
                vocabulary == "none" ? "brute force (40 keyframes)" : "bag of words", keyframes, queries, first,
                queries ? 100.0 * first / queries : 0.0, within_three, queries ? 100.0 * within_three / queries : 0.0,
                median(failed_ms), maxOf(failed_ms), median(success_ms), median(error_mm), maxOf(error_mm));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
