#include "run_frames.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <future>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frame_picture.hpp"
#include "progress.hpp"

namespace ilslam::cli {

FrameLoopResult runFrames(const RunOptions& o, const RunSetup& setup, const RunInputs& in, System& system) {
  const TumDataset& ds = in.dataset;
  const SystemSettings& settings = setup.settings;
  FrameLoopResult r;
  FrameRecords& rec = r.records;
  const std::size_t n = o.max_frames ? std::min(o.max_frames, ds.size()) : ds.size();
  std::vector<std::size_t> fed;
  for (std::size_t i = 0; i < n; ++i) {
    if (!o.kidnaps.empty() && insideGap(o.kidnaps, ds.record(0).rgb_stamp, ds.record(i).rgb_stamp)) {
      ++r.cut;
      continue;
    }
    fed.push_back(i);
    r.fed_stamps.push_back(ds.record(i).rgb_stamp);
  }
  ProgressBar bar("run");
  spdlog::info("tracking {} frames of {}", n, o.dataset.string());
  const auto start = std::chrono::steady_clock::now();
  // Image decoding overlaps with tracking: the next frame is loaded on another thread meanwhile, and its detection
  // starts as soon as it is decoded (while the current frame is still being tracked).
  const bool prefetch = !in.detections;
  const bool rgb_order = settings.camera.rgb_order;  // frames in RGB order (ORB-SLAM's Camera.RGB: 1): to BGR
  auto load = [&ds, &system, prefetch, rgb_order](std::size_t i) {
    return std::async(std::launch::async, [&ds, &system, prefetch, rgb_order, i] {
      RgbdFrame f = ds.load(i);
      if (rgb_order) cv::cvtColor(f.rgb, f.rgb, cv::COLOR_RGB2BGR);
      if (prefetch) system.prefetchDetection(f.rgb, f.timestamp);
      return f;
    });
  };
  const bool write = !o.out.empty();
  std::future<RgbdFrame> next = fed.empty() ? std::future<RgbdFrame>() : load(fed[0]);
  std::string first_skip;
  std::size_t reached = n;  // frames gone through (fewer when interrupted)
  for (std::size_t k = 0; k < fed.size(); ++k) {
    const std::size_t i = fed[k];
    // Polled between frames: an interrupted run stops here, joins its threads and writes what it has tracked.
    if (o.stop_requested && o.stop_requested()) {
      r.partial = true;
      reached = i;
      break;
    }
    RgbdFrame f;
    try {
      f = next.get();
      if (k + 1 < fed.size()) next = load(fed[k + 1]);
    } catch (const InputError& e) {
      if (k + 1 < fed.size()) next = load(fed[k + 1]);
      // Real recordings have unreadable frames now and then: skip them, keep going.
      spdlog::warn("skipping frame {}: {}", i, e.what());
      if (first_skip.empty()) first_skip = e.what();
      ++r.skipped;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Detection> file_dets;
    FrameInput input;
    if (in.detections) {
      file_dets = in.detections->at(f.timestamp);
      input.detections = &file_dets;
    }
    const TrackOutput out = system.track(f.rgb, f.depth, f.timestamp, input);
    rec.addFrame(f.timestamp, out, settings.dynamic.enabled);
    if (o.save_frames > 0 && write && i % o.save_frames == 0)
      saveFramePicture(o.out / "frames" / fmt::format("{:06d}_{}.png", i, toString(out.mode)), f.rgb, out,
                       settings.quality.threshold);
    if (!setup.masks.empty() && !out.raw_points.empty()) {
      const cv::Mat m = cv::imread((setup.masks / ds.record(i).rgb.filename()).string(), cv::IMREAD_UNCHANGED);
      if (!m.empty()) rec.scoreRemoval(out, m);
    }
    const auto frame_time = std::chrono::steady_clock::now() - t0;
    rec.addTimes(f.timestamp, out, std::chrono::duration<double, std::milli>(frame_time).count());
    if (o.save_masks && write)
      saveDynamicMask(o.out / "masks" / ds.record(i).rgb.filename(), out.dynamic_mask, f.rgb.size());
    if (o.progress) bar.update(i + 1, n);
  }
  if (o.progress) bar.finish();
  if (next.valid()) next.wait();  // the frame loading ahead (and its prefetch) ends before the threads are joined
  system.shutdown();
  if (!r.partial && !fed.empty() && r.skipped == fed.size())
    throw InputError(o.dataset, 0,
                     fmt::format("none of the {} frames could be read; the first: {}", fed.size(), first_skip));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.sequence_s = reached > 1 ? ds.record(reached - 1).rgb_stamp - ds.record(0).rgb_stamp : 0;
  return r;
}

}  // namespace ilslam::cli
