#pragma once
// Photo people of the harder presets: a person cut from a photograph (cutouts.cpp), varied (flips, clothes
// colours, heights) and given a body: vertical slabs on a curve (depth and parallax of a torso), legs that swing
// with the gait, and a body that turns with the walking direction (narrower when seen from the side).
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "sim/actors.hpp"

namespace ilslam::sim {

std::unique_ptr<Actor> makePhotoPerson(int id, const PersonCutout& cutout, std::shared_ptr<WalkPath> path,
                                       std::uint64_t seed, const PhotoPeopleStyle& style);

// Shifts the hue of the clothes (saturated pixels that are not skin-coloured) by hue_shift (OpenCV hue units,
// 0..180) and scales their brightness by `gain`, inside the alpha mask. Deterministic.
cv::Mat recolourClothes(const cv::Mat& image, const cv::Mat& alpha, int hue_shift, double gain);

}  // namespace ilslam::sim
