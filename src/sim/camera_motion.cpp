#include "sim/camera_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/random.hpp"

namespace ilslam::sim {

Eigen::Isometry3d lookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // points down
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

Eigen::Isometry3d interpolate(const Trajectory& tr, double t) {
  if (tr.empty()) throw std::invalid_argument("interpolate: empty trajectory");
  if (t <= tr.front().timestamp) return tr.front().isometry();
  if (t >= tr.back().timestamp) return tr.back().isometry();
  auto it = std::upper_bound(tr.begin(), tr.end(), t, [](double v, const StampedPose& p) { return v < p.timestamp; });
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double w = (t - a.timestamp) / (b.timestamp - a.timestamp);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = a.rotation.normalized().slerp(w, b.rotation.normalized()).toRotationMatrix();
  T.translation() = (1 - w) * a.translation + w * b.translation;
  return T;
}

namespace {

// Smooth pseudo-random shake: a few sinusoids between 0.3 and 3 Hz with seeded phases, normalised to unit RMS.
class Shake {
 public:
  explicit Shake(std::uint64_t seed) {
    Rng rng(seed);
    for (auto& c : comps_) c = {rng.uniform(0.3, 3.0), rng.uniform(0, 2 * M_PI), rng.uniform(0.5, 1.0)};
    double power = 0;
    for (const auto& c : comps_) power += 0.5 * c.amp * c.amp;
    norm_ = 1.0 / std::sqrt(power);
  }
  double operator()(double t) const {
    double v = 0;
    for (const auto& c : comps_) v += c.amp * std::sin(2 * M_PI * c.freq * t + c.phase);
    return v * norm_;
  }

 private:
  struct Comp {
    double freq, phase, amp;
  };
  Comp comps_[5];
  double norm_;
};

// A smooth bump: 0 outside [a, b], rising and falling with a raised cosine, `cycles` full oscillations inside.
double oscillation(double t, double a, double b, double cycles) {
  if (t <= a || t >= b) return 0.0;
  const double u = (t - a) / (b - a);
  const double envelope = std::sin(M_PI * u);  // fades in and out, so the motion has no jumps
  return envelope * std::sin(2 * M_PI * cycles * u);
}

class PresetMotion : public CameraMotion {
 public:
  PresetMotion(std::string preset, const Eigen::Vector3d& start, const Eigen::Vector3d& look_at,
               const JitterOptions& jitter, std::uint64_t seed)
      : preset_(std::move(preset)), start_(start), look_at_(look_at), jitter_(jitter) {
    for (int k = 0; k < 6; ++k) shakes_.emplace_back(hash3(seed, 0xCA3, k));
    base_ = lookAt(start, look_at);
  }

  Eigen::Isometry3d pose(double t) const override {
    Eigen::Isometry3d T = base_;
    // Motion periods repeat every 30 s, so sequences of any length keep moving.
    const double c = std::fmod(t, 30.0);
    if (preset_ == "xyz") {
      // 10 s along the camera's x, then y, then z (as the TUM operator moved the Kinect), about +-0.25 m.
      const Eigen::Vector3d d(0.30 * oscillation(c, 0, 10, 2), 0.18 * oscillation(c, 10, 20, 2),
                              0.25 * oscillation(c, 20, 30, 2));
      T.translation() += base_.linear() * d;
    } else if (preset_ == "rpy") {
      // Roll, pitch and yaw in turn, about +-15..20 degrees, about the camera centre.
      const double deg = M_PI / 180;
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(18 * deg * oscillation(c, 20, 30, 2), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(12 * deg * oscillation(c, 10, 20, 2), Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(20 * deg * oscillation(c, 0, 10, 2), Eigen::Vector3d::UnitY()))
                                    .toRotationMatrix();
      T.linear() = base_.linear() * R;
    } else if (preset_ == "halfsphere") {
      // On a sphere of 0.5 m radius around a centre 0.5 m in front of the start, always looking at the scene:
      // azimuth sweeps +-60 degrees, elevation 0..40 degrees.
      const Eigen::Vector3d forward = (look_at_ - start_).normalized();
      const Eigen::Vector3d centre = start_ + 0.5 * forward;
      const double az = (60 * M_PI / 180) * std::sin(2 * M_PI * t / 15.0);
      const double el = (20 * M_PI / 180) * (1 - std::cos(2 * M_PI * t / 10.0));
      const Eigen::Vector3d back = -forward;
      const Eigen::Vector3d side = back.cross(Eigen::Vector3d::UnitZ()).normalized();
      const Eigen::Vector3d dir =
          (std::cos(el) * (std::cos(az) * back + std::sin(az) * side) + std::sin(el) * Eigen::Vector3d::UnitZ())
              .normalized();
      T = lookAt(centre + 0.5 * dir, look_at_);
    } else if (preset_ == "turn") {
      T = turnPose(t);
    } else if (preset_ == "loop") {
      T = loopPose(t);
    } else if (preset_ != "static") {
      throw std::logic_error("unreachable");
    }
    const double deg = M_PI / 180;
    const Eigen::Vector3d dt(shakes_[0](t), shakes_[1](t), shakes_[2](t));
    const Eigen::Matrix3d dR =
        (Eigen::AngleAxisd(jitter_.rotation_deg * deg * shakes_[3](t), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(jitter_.rotation_deg * deg * shakes_[4](t), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(jitter_.rotation_deg * deg * shakes_[5](t), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    T.translation() += jitter_.translation_m * dt;
    T.linear() = T.linear() * dR;
    return T;
  }

 private:
  // A slow turn about the vertical through the start, facing each wall in turn: per 15 s, 10 s facing a wall
  // (panning +-8 deg and swaying +-0.1 m sideways, as a person looks around) and a 5 s turn of 90 deg.
  Eigen::Isometry3d turnPose(double t) const {
    const double deg = M_PI / 180, period = 15.0;
    const int wall = static_cast<int>(std::floor(t / period));
    const double c = t - wall * period;
    double yaw = 90 * deg * wall;
    if (c > 10.0) yaw += 90 * deg * 0.5 * (1 - std::cos(M_PI * (c - 10.0) / 5.0));
    yaw += 8 * deg * oscillation(c, 0, 10, 1);
    const Eigen::Vector3d forward = look_at_ - start_;
    const Eigen::Vector3d dir = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * forward;  // clockwise from above
    const Eigen::Vector3d side = dir.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d position = start_ + 0.1 * oscillation(c, 0, 10, 1.5) * side;
    return lookAt(position, position + dir);
  }

  // A walk around the room that returns to its start: on a circle of 0.5 m radius, always facing outwards and 30 deg
  // down (each wall 1.7-2.5 m away in the office), one full turn clockwise every 20 s at a steady 18 deg/s, bobbing +-5
  // cm; at t = 20 s the camera is back at the start pose, and a longer sequence goes round again (revisiting the
  // start).
  Eigen::Isometry3d loopPose(double t) const {
    const double period = 20.0, radius = 0.5;
    const double yaw = 2 * M_PI * t / period;
    const Eigen::Vector3d forward = look_at_ - start_;
    const Eigen::Vector3d dir = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * forward;
    const Eigen::Vector3d h0 = Eigen::Vector3d(forward.x(), forward.y(), 0).normalized();
    const Eigen::Vector3d h = Eigen::Vector3d(dir.x(), dir.y(), 0).normalized();
    const Eigen::Vector3d position =
        start_ + radius * (h - h0) + Eigen::Vector3d(0, 0, 0.05 * std::sin(2 * M_PI * t / 5.0));
    // Looking 30 degrees down: the textured floor and the furniture stay in view between the plain walls' posters.
    return lookAt(position, position + h + Eigen::Vector3d(0, 0, -std::tan(30 * M_PI / 180)));
  }

  std::string preset_;
  Eigen::Vector3d start_, look_at_;
  JitterOptions jitter_;
  std::vector<Shake> shakes_;
  Eigen::Isometry3d base_;
};

class TrajectoryMotion : public CameraMotion {
 public:
  TrajectoryMotion(Trajectory tr, const Eigen::Isometry3d& start) : tr_(std::move(tr)) {
    if (tr_.size() < 2) throw std::invalid_argument("the camera trajectory needs at least 2 poses");
    offset_ = start * tr_.front().isometry().inverse();
  }
  Eigen::Isometry3d pose(double t) const override { return offset_ * interpolate(tr_, tr_.front().timestamp + t); }

 private:
  Trajectory tr_;
  Eigen::Isometry3d offset_;
};

}  // namespace

std::unique_ptr<CameraMotion> makeCameraMotion(const std::string& preset, const Eigen::Vector3d& start,
                                               const Eigen::Vector3d& look_at, const JitterOptions& jitter,
                                               std::uint64_t seed) {
  if (preset != "xyz" && preset != "rpy" && preset != "halfsphere" && preset != "static" && preset != "turn" &&
      preset != "loop")
    throw std::invalid_argument("unknown camera motion '" + preset +
                                "' (expected xyz, rpy, halfsphere, static, turn, loop or tum:NAME)");
  return std::make_unique<PresetMotion>(preset, start, look_at, jitter, seed);
}

std::unique_ptr<CameraMotion> makeTrajectoryMotion(const Trajectory& trajectory, const Eigen::Isometry3d& start) {
  return std::make_unique<TrajectoryMotion>(trajectory, start);
}

}  // namespace ilslam::sim
