#include "run_inputs.hpp"

#include <spdlog/spdlog.h>

#include "eval/bonn_groundtruth.hpp"
#include "io/sim_meta.hpp"
#include "io/trajectory_io.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

RunInputs readInputs(const RunOptions& o, const RunSetup& setup) {
  std::optional<DetectionsFile> detections;
  if (!setup.detections.empty()) detections = DetectionsFile::read(setup.detections);
  DatasetOptions dopt;
  dopt.associations = o.associations;
  const PinholeCamera& camera = setup.settings.camera;
  dopt.depth_factor = camera.depth_factor;
  dopt.image_size = cv::Size(camera.width, camera.height);  // a wrong size names its image
  RunInputs in{TumDataset::open(o.dataset, dopt), std::move(detections), std::nullopt, false, {}};
  std::error_code ec;
  const bool sim = fs::exists(o.dataset / "meta.json", ec);
  if (auto gt_file = in.dataset.groundTruth()) {
    in.ground_truth = readTrajectory(*gt_file);
    // A Bonn RGB-D Dynamic sequence (the folder, or the camera, says so; never a sim sequence, whose ground truth is
    // the camera's) has marker poses: turned into camera poses here, for ATE and RPE only (written nowhere).
    in.ground_truth_bonn = !sim && (cameraPresetForFolder(o.dataset) == "bonn" || setup.settings.camera.name == "bonn");
    if (in.ground_truth_bonn) {
      *in.ground_truth = bonnGroundTruthToCamera(*in.ground_truth);
      spdlog::info("ground truth: Bonn RGB-D Dynamic marker poses, converted to camera poses for the evaluation");
    }
  }
  in.gaps = o.kidnaps;
  if (in.gaps.empty() && sim)
    for (const auto& [start, duration] : readSimMetaKidnaps(o.dataset / "meta.json"))
      in.gaps.push_back({start, duration});
  return in;
}

}  // namespace ilslam::cli
