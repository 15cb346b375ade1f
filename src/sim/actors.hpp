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

struct WalkStyle;

// Where a walker is and what it does at a time: a path through waypoints with speed changes, turns and pauses.
class WalkPath {
 public:
  struct Leg {
    double t0, t1;             // time interval of the leg
    Eigen::Vector2d from, to;  // floor positions; from == to for a pause
  };
  WalkPath(const StageArea& area, double duration, double start_time, bool start_left, std::uint64_t seed);
  // Walks as people walk in the TUM recordings (walk_styles.cpp): 1.0-1.5 m/s, stops, turns, some walkers
  // coming up close in front of the camera (WalkStyle::close_min_m .. close_max_m) and standing there.
  static WalkPath realistic(const StageArea& area, const WalkStyle& style, double duration, double start_time,
                            int walker, std::uint64_t seed);
  Eigen::Vector2d position(double t) const;
  // Where the walker is seen from a camera at `camera` (floor plane): the path's position, stepped back along the
  // line of sight to keep at least keep_from_camera_m (people do not let a camera come at them; a path planned
  // around the camera's start would otherwise put the lens inside a person once the camera moves).
  Eigen::Vector2d positionSeenFrom(double t, const Eigen::Vector2d& camera) const;
  double heading(double t) const;   // yaw of the walking direction (rad, 0 = +x)
  double distance(double t) const;  // metres walked since the start (drives the gait)
  bool moving(double t) const;
  const std::vector<Leg>& legs() const { return legs_; }

 private:
  WalkPath() = default;
  void measureDistances();
  std::vector<Leg> legs_;
  std::vector<double> distance_at_leg_;
  double keep_from_camera_m_ = 0;  // 0: the path as planned
};

class Actor {
 public:
  virtual ~Actor() = default;
  // Appends the actor's quads at time t; `viewer` is the camera position (billboards turn towards it).
  virtual void emit(double t, const Eigen::Vector3d& viewer, std::vector<Quad>& out) const = 0;
  // How far the person's body moves from t to t + dt (world, metres): for motion blur of people.
  virtual Eigen::Vector3d displacement(double /*t*/, double /*dt*/) const { return Eigen::Vector3d::Zero(); }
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

// How walkers move (the realistic style of the harder presets; the classic style is WalkPath's constructor).
struct WalkStyle {
  bool realistic = false;                   // false: the classic walks (0.6-1.4 m/s)
  double speed_min = 1.0, speed_max = 1.5;  // m/s
  bool start_in_view = false;               // walkers are in front of the camera in the first frame
  double close_prob = 0.0;                  // probability that a crossing is replaced by a visit close to the camera
  double first_close_s = -1;                // >= 0: walker 1 starts a close visit at once (for short sequences)
  double close_min_m = 0.55, close_max_m = 0.85;  // distance of a close visit from the camera (floor plane)
  // Walkers keep at least this far from the camera's true position (floor plane; 0: no limit).
  double keep_from_camera_m = 0.0;
  double close_stand_min_s = 1.2, close_stand_max_s = 2.5;
  Eigen::Vector2d camera_xy{0, -0.3};  // the camera's start position on the floor plane
  Eigen::Vector2d camera_dir{0, 1};    // and its viewing direction there (unit)
};

// Photo people of the harder presets: more cut-outs and variants, bodies with depth, turning with the walk.
struct PhotoPeopleStyle {
  bool variety = false;      // horizontal flips, colour / brightness shifts of the clothes, height 1.55-1.9 m
  bool body = false;         // curved body of vertical slabs, swinging legs, turning with the walking direction
  int slabs = 5;             // vertical slabs across the body
  double bulge_m = 0.12;     // the middle slab is this much nearer than the edges
  double max_turn_deg = 65;  // the body turns with the walk, but at most this far from facing the camera
};

struct ActorOptions {
  std::string behaviour = "walking";  // walking | sitting | none
  // articulated | billboard | mixed (first articulated, second billboard, ...) | photo (every person a photo
  // person with the PhotoPeopleStyle below)
  std::string kind = "mixed";
  int count = 2;
  WalkStyle walk;
  PhotoPeopleStyle photo;
};

// Throws std::invalid_argument for an unknown behaviour or kind. Billboards need cut-outs; without any, all
// actors are articulated (the caller is told through `used_billboards`).
std::vector<std::unique_ptr<Actor>> makeActors(const Scene& scene, const ActorOptions& options, double start_time,
                                               double duration, std::uint64_t seed,
                                               const std::vector<PersonCutout>& cutouts, int* used_billboards);

}  // namespace ilslam::sim
