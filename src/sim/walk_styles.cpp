// The realistic walking style of the harder presets: walking speeds of real people (1.0-1.5 m/s), stops and
// turns, walkers in view from the first frame, and visits close to the camera where one person fills most of the
// image for a second or more (issue 17: what the TUM walking sequences show and our classic walks did not).
#include <cmath>
#include <stdexcept>

#include "sim/actors.hpp"
#include "sim/random.hpp"

namespace ilslam::sim {

WalkPath WalkPath::realistic(const StageArea& a, const WalkStyle& st, double duration, double start_time, int walker,
                             std::uint64_t seed) {
  if (!std::isfinite(duration) || !std::isfinite(start_time) || duration < 0)
    throw std::invalid_argument("walk path: duration and start time must be finite");
  if (!(st.speed_min > 0) || st.speed_max < st.speed_min)
    throw std::invalid_argument("walk path: speeds must be positive, min <= max");
  Rng rng(seed);
  WalkPath w;
  w.keep_from_camera_m_ = st.keep_from_camera_m;
  const double mid = 0.5 * (a.x_min + a.x_max), half = 0.5 * (a.x_max - a.x_min);
  const double side = walker % 2 == 0 ? -1.0 : 1.0;
  auto stageY = [&] { return rng.uniform(a.y_min, a.y_max); };
  // Off the stage to one side, out of the start view.
  auto offStage = [&](bool right) {
    return Eigen::Vector2d(right ? a.x_max + rng.uniform(0.3, 0.8) : a.x_min - rng.uniform(0.3, 0.8), stageY());
  };
  Eigen::Vector2d p =
      st.start_in_view ? Eigen::Vector2d(mid + side * rng.uniform(0.05, 0.4) * half, stageY()) : offStage(side > 0);
  double t = start_time;
  auto walkTo = [&](const Eigen::Vector2d& q, double speed) {
    const double dt = (q - p).norm() / speed;
    w.legs_.push_back({t, t + dt, p, q});
    t += dt;
    p = q;
  };
  auto pause = [&](double seconds) {
    w.legs_.push_back({t, t + seconds, p, p});
    t += seconds;
  };
  const Eigen::Vector2d dir = st.camera_dir.normalized(), across(dir.y(), -dir.x());
  bool first = true;
  while (t < start_time + duration + 1.0) {
    const double speed = rng.uniform(st.speed_min, st.speed_max);
    const bool go_right = p.x() < mid;
    const bool scheduled = first && walker == 0 && st.first_close_s >= 0;
    if (scheduled || rng.uniform() < st.close_prob) {
      // Up to the camera, standing there (looking at something on the desk behind it, talking to the operator),
      // then away to a side: 60-80 % of the image for the stand.
      if (scheduled && st.first_close_s > 0) pause(st.first_close_s);
      const Eigen::Vector2d q =
          st.camera_xy + rng.uniform(st.close_min_m, st.close_max_m) * dir + rng.uniform(-0.1, 0.1) * across;
      // The last 0.4 m straight towards the camera, so that the person stands facing it (full width).
      walkTo(q + 0.4 * dir, speed);
      walkTo(q, 0.6 * speed);  // people slow down before they stop
      pause(rng.uniform(st.close_stand_min_s, st.close_stand_max_s));
      walkTo(offStage(rng.uniform() < 0.5), speed);
    } else if (rng.uniform() < 0.25) {
      // Stop midway, stand, then turn back or go on.
      walkTo(Eigen::Vector2d(rng.uniform(a.x_min * 0.4, a.x_max * 0.4), stageY()), speed);
      pause(rng.uniform(0.3, 1.5));
    } else {
      walkTo(offStage(go_right), speed);
      if (rng.uniform() < 0.4) pause(rng.uniform(0.5, 2.0));
    }
    first = false;
  }
  w.measureDistances();
  return w;
}

}  // namespace ilslam::sim
