#pragma once
// Building blocks of the scenes (scene.cpp, scenes_extra.cpp): walls in their own 2D coordinates, door and
// window frames, skirting, rooms, desks and chairs.
#include <vector>

#include "sim/scene.hpp"

namespace ilslam::sim::parts {

TexturePtr tex(const cv::Mat& img, double mu, double mv, bool tiled = true);

struct Wall {
  Eigen::Vector3d corner, right, up, inward;
  double width, height;
};

// A quad on a wall, given in the wall's own 2D coordinates, pushed `out` metres towards the room.
void wallQuad(std::vector<Quad>& q, const Eigen::Vector3d& corner, const Eigen::Vector3d& right,
              const Eigen::Vector3d& up, const Eigen::Vector3d& inward, double x, double y, double w, double h,
              TexturePtr t, double out = 0.004);
// The four walls of a box room, seen from inside: far (+y), back (-y), left (-x), right (+x).
std::vector<Wall> roomWalls(double x0, double x1, double y0, double y1, double h);
void addFrame(std::vector<Quad>& q, const Wall& w, double x, double y, double width, double height, double bar,
              double depth, const TexturePtr& t, bool bottom);
void addSkirting(std::vector<Quad>& q, const std::vector<Wall>& walls, const TexturePtr& t);
void addRoom(Scene& s, const TexturePtr& floor, const TexturePtr& ceiling, const std::vector<TexturePtr>& walls_tex,
             double x0, double x1, double y0, double y1, double h);
void addDesk(Scene& s, const Eigen::Vector3d& centre, double width, double depth, const TexturePtr& top,
             const TexturePtr& metal);
void addChair(Scene& s, const Eigen::Vector3d& seat_centre, const TexturePtr& cloth, const TexturePtr& metal);

}  // namespace ilslam::sim::parts

namespace ilslam::sim {
// The scenes of scenes_extra.cpp (see makeScene).
Scene makeLab(std::uint64_t seed, const PhotoLibrary* photos);
Scene makeCorridor(std::uint64_t seed, const PhotoLibrary* photos);
Scene makeDesk(std::uint64_t seed, const PhotoLibrary* photos);
}  // namespace ilslam::sim
