#pragma once
// Person cut-outs for billboard actors: people found in real photographs by YOLOv8-seg, cut out with their masks.
#include <filesystem>
#include <vector>

#include "sim/actors.hpp"

namespace ilslam::sim {

// Runs the segmentation model over the images of `images_dir` (sorted by name; .png/.jpg) and keeps people with
// score >= 0.5 whose box is at least `min_height` pixels tall and not cut by the image border at the top or the
// bottom (whole figures). Throws std::runtime_error when the model cannot be loaded.
std::vector<PersonCutout> findPersonCutouts(const std::filesystem::path& images_dir,
                                            const std::filesystem::path& seg_model, int min_height = 200,
                                            std::size_t max_count = 6);

}  // namespace ilslam::sim
