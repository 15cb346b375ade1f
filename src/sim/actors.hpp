#pragma once
// People moving through a synthetic scene: articulated figures (textured boxes for head, torso, arms and legs,
// with a walking gait or seated motions) and billboards cut from real photographs of people.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/texture.hpp"

namespace ilslam::sim {

// Where a walker is and what it does at a time: a path through waypoints with speed changes, turns and pauses.
class WalkPath {
 public:
  struct Leg {
    double t0, t1;              // time interval of the leg
    Eigen::Vector2d from, to;   // floor positions; from == to for a pause
  };
  WalkPath(const StageArea& area, double duration, double start_time, bool start_left, std::uint64_t seed);
  Eigen::Vector2d position(double t) const;
  double heading(double t) const;       // yaw of the walking direction (rad, 0 = +x)
  double distance(double t) const;      // metres walked since the start (drives the gait)
  bool moving(double t) const;
  const std::vector<Leg>& legs() const { return legs_; }

 private:
  std::vector<Leg> legs_;
  std::vector<double> distance_at_leg_;
};

class Actor {
 public:
  virtual ~Actor() = default;
  // Appends the actor's quads at time t; `viewer` is the camera position (billboards turn towards it).
  virtual void emit(double t, const Eigen::Vector3d& viewer, std::vector<Quad>& out) const = 0;
  int id() const { return id_; }

 protected:
  explicit Actor(int id) : id_(id) {}
  int id_;
};

// A person photographed upright, cut out with a segmentation mask (alpha), to be shown on a billboard.
struct PersonCutout {
  cv::Mat image;  // CV_8UC3
  cv::Mat alpha;  // CV_8UC1, 255 inside the person
  std::string source;
};

struct ActorOptions {
  std::string behaviour = "walking";  // walking | sitting | none
  std::string kind = "mixed";         // articulated | billboard | mixed (first articulated, second billboard, ...)
  int count = 2;
};

// Throws std::invalid_argument for an unknown behaviour or kind. Billboards need cut-outs; without any, all
// actors are articulated (the caller is told through `used_billboards`).
std::vector<std::unique_ptr<Actor>> makeActors(const Scene& scene, const ActorOptions& options, double start_time,
                                               double duration, std::uint64_t seed,
                                               const std::vector<PersonCutout>& cutouts, int* used_billboards);

}  // namespace ilslam::sim
