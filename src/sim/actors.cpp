#include "sim/actors.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sim/photo_people.hpp"
#include "sim/random.hpp"

namespace ilslam::sim {

using V3 = Eigen::Vector3d;

WalkPath::WalkPath(const StageArea& a, double duration, double start_time, bool start_left, std::uint64_t seed) {
  // A non-finite time would give no legs (NaN) or never end (inf); every query below needs at least one leg.
  if (!std::isfinite(duration) || !std::isfinite(start_time) || duration < 0)
    throw std::invalid_argument("walk path: duration and start time must be finite");
  Rng rng(seed);
  // Walkers start just outside the stage on one side and cross to the other, again and again: each crossing ends
  // at a random depth; some come close to the camera (large image coverage), some pause or stop halfway and turn.
  // At the start they are already somewhere on the stage (TUM's walking sequences show people from the first frame).
  const double margin = 0.6;
  const double mid = 0.5 * (a.x_min + a.x_max), half = 0.5 * (a.x_max - a.x_min);
  Eigen::Vector2d p(start_left ? mid - rng.uniform(0.2, 0.9) * half : mid + rng.uniform(0.2, 0.9) * half,
                    rng.uniform(a.y_min, a.y_max));
  bool go_right = start_left;
  double t = start_time;
  while (t < start_time + duration + 1.0) {
    double target_x;
    if (rng.uniform() < 0.25) target_x = rng.uniform(a.x_min * 0.4, a.x_max * 0.4);  // stop midway, then turn
    else target_x = go_right ? a.x_max + rng.uniform(0.0, margin) : a.x_min - rng.uniform(0.0, margin);
    const double close = rng.uniform() < 0.3 ? a.y_min : rng.uniform(a.y_min, a.y_max);
    const Eigen::Vector2d q(target_x, close);
    const double speed = rng.uniform(0.6, 1.4);
    const double dt = (q - p).norm() / speed;
    legs_.push_back({t, t + dt, p, q});
    t += dt;
    p = q;
    if (rng.uniform() < 0.45) {  // pause
      const double pause = rng.uniform(0.5, 2.0);
      legs_.push_back({t, t + pause, p, p});
      t += pause;
    }
    go_right = p.x() < 0.5 * (a.x_min + a.x_max);
  }
  measureDistances();
}

void WalkPath::measureDistances() {
  double d = 0;
  distance_at_leg_.clear();
  for (const auto& l : legs_) {
    distance_at_leg_.push_back(d);
    d += (l.to - l.from).norm();
  }
}

namespace {
template <typename Legs>
std::size_t legAt(const Legs& legs, double t) {
  auto it = std::upper_bound(legs.begin(), legs.end(), t, [](double v, const auto& l) { return v < l.t1; });
  return it == legs.end() ? legs.size() - 1 : static_cast<std::size_t>(it - legs.begin());
}
}  // namespace

Eigen::Vector2d WalkPath::position(double t) const {
  const Leg& l = legs_[legAt(legs_, t)];
  const double a = std::clamp((t - l.t0) / std::max(1e-9, l.t1 - l.t0), 0.0, 1.0);
  return l.from + a * (l.to - l.from);
}

Eigen::Vector2d WalkPath::positionSeenFrom(double t, const Eigen::Vector2d& camera) const {
  const Eigen::Vector2d xy = position(t), away = xy - camera;
  const double d = away.norm();
  if (keep_from_camera_m_ <= 0 || d >= keep_from_camera_m_ || d < 1e-9) return xy;
  return camera + away * (keep_from_camera_m_ / d);
}

double WalkPath::distance(double t) const {
  const std::size_t k = legAt(legs_, t);
  const Leg& l = legs_[k];
  const double a = std::clamp((t - l.t0) / std::max(1e-9, l.t1 - l.t0), 0.0, 1.0);
  return distance_at_leg_[k] + a * (l.to - l.from).norm();
}

bool WalkPath::moving(double t) const {
  const Leg& l = legs_[legAt(legs_, t)];
  return (l.to - l.from).norm() > 1e-9;
}

double WalkPath::heading(double t) const {
  // Direction of travel, blended over +-0.3 s so that turns at waypoints take time instead of snapping.
  double sx = 0, sy = 0;
  for (int k = -3; k <= 3; ++k) {
    const double tk = t + 0.1 * k;
    std::size_t i = legAt(legs_, tk);
    while (i > 0 && (legs_[i].to - legs_[i].from).norm() < 1e-9) --i;  // a pause keeps the last direction
    const Eigen::Vector2d d = (legs_[i].to - legs_[i].from).normalized();
    sx += d.x();
    sy += d.y();
  }
  return std::atan2(sy, sx);
}

namespace {

struct BodyTextures {
  TexturePtr shirt, trousers, skin, face, hair, shoes;
};

BodyTextures makeBodyTextures(std::uint64_t seed) {
  using namespace textures;
  Rng rng(seed);
  const cv::Vec3f shirt(rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f));
  const cv::Vec3f trousers = rng.uniform() < 0.6 ? cv::Vec3f(0.45f, 0.28f, 0.15f) : cv::Vec3f(0.2f, 0.2f, 0.22f);
  const cv::Vec3f skin = rng.uniform() < 0.5 ? cv::Vec3f(0.55f, 0.66f, 0.85f) : cv::Vec3f(0.30f, 0.40f, 0.55f);
  auto tex = [](const cv::Mat& m, double mu, double mv, bool tiled = true) {
    auto t = std::make_shared<Texture>(m, mu, mv);
    t->tiled = tiled;
    return TexturePtr(t);
  };
  cv::Mat shirt_img = fabric(256, seed + 1, shirt);
  if (rng.uniform() < 0.5)  // stripes
    for (int y = 0; y < 256; y += 32) cv::rectangle(shirt_img, {0, y}, {256, y + 10}, cv::Scalar(230, 230, 230), -1);
  return {tex(shirt_img, 0.3, 0.3),
          tex(fabric(256, seed + 2, trousers), 0.25, 0.25),
          tex(fractalNoise(64, seed + 3, skin * 0.85f, skin, 4, 2, 0.5), 0.2, 0.2),
          tex(face(128, seed + 4, skin), 0.2, 0.25, false),
          tex(fractalNoise(64, seed + 5, {0.05f, 0.07f, 0.1f}, {0.15f, 0.18f, 0.22f}, 8, 2, 0.5), 0.2, 0.2),
          tex(fractalNoise(32, seed + 6, {0.05f, 0.05f, 0.05f}, {0.15f, 0.15f, 0.15f}, 4, 2, 0.5), 0.2, 0.2)};
}

// Joint angles of one body pose (radians; positive swings a limb forward).
struct BodyPose {
  double hip_l = 0, hip_r = 0, knee_l = 0, knee_r = 0, shoulder_l = 0, shoulder_r = 0, elbow_l = 0, elbow_r = 0;
  double pelvis_height = 0.92, torso_lean = 0, head_yaw = 0;
};

class ArticulatedPerson : public Actor {
 public:
  ArticulatedPerson(int id, std::uint64_t seed, std::shared_ptr<WalkPath> path, const V3* seat)
      : Actor(id),
        tex_(makeBodyTextures(seed)),
        path_(std::move(path)),
        seat_(seat ? *seat : V3::Zero()),
        seated_(seat != nullptr),
        phase_(uniform01(mix64(seed)) * 6.28),
        scale_(0.93 + 0.14 * uniform01(mix64(seed + 1))) {}

  void emit(double t, const V3& viewer, std::vector<Quad>& out) const override {
    BodyPose p;
    V3 root;
    double yaw;
    if (seated_) {
      // Seated, facing the desk (+y): slow sway, head turns, arms moving on the desk (well under 0.2 m/s).
      root = seat_ + V3(0.02 * std::sin(0.5 * t + phase_), 0.03 * std::sin(0.31 * t + phase_), 0.08);
      yaw = 0.0;
      p.pelvis_height = root.z();
      p.hip_l = p.hip_r = M_PI / 2;
      p.knee_l = p.knee_r = -M_PI / 2;
      p.torso_lean = 0.12 + 0.08 * std::sin(0.4 * t + phase_);
      p.shoulder_l = 0.9 + 0.25 * std::sin(0.7 * t + phase_);
      p.shoulder_r = 0.8 + 0.3 * std::sin(0.55 * t + 2 * phase_);
      p.elbow_l = p.elbow_r = 0.6;
      p.head_yaw = 0.35 * std::sin(0.25 * t + phase_);
    } else {
      const Eigen::Vector2d xy = path_->positionSeenFrom(t, viewer.head<2>());
      yaw = path_->heading(t) - M_PI / 2;  // the body's forward axis is +y
      const double stride = 1.3;           // metres per gait cycle
      const double phi = 2 * M_PI * path_->distance(t) / stride + phase_;
      const double amp = path_->moving(t) ? 1.0 : 0.0;
      p.hip_l = amp * 0.45 * std::sin(phi);
      p.hip_r = -p.hip_l;
      p.knee_l = -amp * 0.6 * std::max(0.0, std::sin(phi + 1.8));
      p.knee_r = -amp * 0.6 * std::max(0.0, std::sin(phi + 1.8 + M_PI));
      p.shoulder_l = -0.7 * p.hip_l;
      p.shoulder_r = -0.7 * p.hip_r;
      p.elbow_l = p.elbow_r = 0.25 + amp * 0.15;
      p.pelvis_height = 0.92 + amp * 0.025 * std::abs(std::cos(phi));
      root = V3(xy.x(), xy.y(), p.pelvis_height);
      p.head_yaw = 0.15 * std::sin(0.3 * t + phase_);
    }
    buildBody(root, yaw, p, out);
  }

  V3 displacement(double t, double dt) const override {
    if (seated_) return V3::Zero();
    const Eigen::Vector2d d = path_->position(t + dt) - path_->position(t);
    return V3(d.x(), d.y(), 0);
  }

 private:
  void buildBody(const V3& root, double yaw, const BodyPose& p, std::vector<Quad>& out) const {
    const double s = scale_;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, V3::UnitZ()).toRotationMatrix();
    auto swing = [](double a) { return Eigen::AngleAxisd(a, V3::UnitX()).toRotationMatrix(); };
    // A limb: a box hanging from `joint` (body frame), rotated by `rot` (body frame), of given size.
    auto limb = [&](const V3& joint, const Eigen::Matrix3d& rot, const V3& size, const TexturePtr& t) {
      const V3 centre_body = joint + rot * V3(0, 0, -size.z() / 2);
      addOriented(out, root + R * centre_body, R * rot, size, {t, t, t, t, t, t});
    };
    const double hip_w = 0.1 * s, thigh = 0.44 * s, shin = 0.42 * s;
    for (int side : {-1, 1}) {
      const double hip = side < 0 ? p.hip_l : p.hip_r, knee = side < 0 ? p.knee_l : p.knee_r;
      const V3 hip_joint(side * hip_w, 0, 0);
      const Eigen::Matrix3d R1 = swing(hip);
      limb(hip_joint, R1, V3(0.14 * s, 0.15 * s, thigh), tex_.trousers);
      const V3 knee_joint = hip_joint + R1 * V3(0, 0, -thigh);
      const Eigen::Matrix3d R2 = R1 * swing(knee);
      limb(knee_joint, R2, V3(0.12 * s, 0.12 * s, shin), tex_.trousers);
      const V3 ankle = knee_joint + R2 * V3(0, 0, -shin);
      limb(ankle + R2 * V3(0, 0.07 * s, 0.0), R2, V3(0.1 * s, 0.26 * s, 0.06 * s), tex_.shoes);
    }
    const Eigen::Matrix3d lean = swing(p.torso_lean);
    const double torso_h = 0.56 * s;
    addOriented(out, root + R * (lean * V3(0, 0, torso_h / 2)), R * lean, V3(0.38 * s, 0.22 * s, torso_h),
                {tex_.shirt, tex_.shirt, tex_.shirt, tex_.shirt, tex_.shirt, tex_.shirt});
    const V3 neck = lean * V3(0, 0, torso_h);
    const Eigen::Matrix3d head_rot = lean * Eigen::AngleAxisd(p.head_yaw, V3::UnitZ()).toRotationMatrix();
    // The face texture is on the +y (forward) face of the head box: face index 2.
    addOriented(out, root + R * (neck + head_rot * V3(0, 0, 0.15 * s)), R * head_rot, V3(0.19 * s, 0.22 * s, 0.25 * s),
                {tex_.skin, tex_.skin, tex_.face, tex_.hair, tex_.hair, tex_.skin});
    for (int side : {-1, 1}) {
      const double sh = side < 0 ? p.shoulder_l : p.shoulder_r, el = side < 0 ? p.elbow_l : p.elbow_r;
      const V3 shoulder = neck + lean * V3(side * 0.245 * s, 0, -0.06 * s);
      const Eigen::Matrix3d R1 = lean * swing(sh);
      limb(shoulder, R1, V3(0.09 * s, 0.1 * s, 0.3 * s), tex_.shirt);
      const V3 elbow = shoulder + R1 * V3(0, 0, -0.3 * s);
      const Eigen::Matrix3d R2 = R1 * swing(el);
      limb(elbow, R2, V3(0.08 * s, 0.08 * s, 0.27 * s), tex_.skin);
    }
  }

  // A box with arbitrary orientation R (world), as 6 quads of this actor.
  void addOriented(std::vector<Quad>& out, const V3& centre, const Eigen::Matrix3d& R, const V3& size,
                   const std::vector<TexturePtr>& faces) const {
    const V3 ex = R.col(0) * size.x(), ey = R.col(1) * size.y(), ez = R.col(2) * size.z();
    const V3 lo = centre - 0.5 * (ex + ey + ez);
    out.push_back({lo + ex, ey, ez, faces[0], id_});
    out.push_back({lo + ey, -ey, ez, faces[1], id_});
    out.push_back({lo + ey + ex, -ex, ez, faces[2], id_});
    out.push_back({lo, ex, ez, faces[3], id_});
    out.push_back({lo + ez, ex, ey, faces[4], id_});
    out.push_back({lo + ey, ex, -ey, faces[5], id_});
  }

  BodyTextures tex_;
  std::shared_ptr<WalkPath> path_;
  V3 seat_;
  bool seated_;
  double phase_, scale_;
};

class BillboardPerson : public Actor {
 public:
  BillboardPerson(int id, const PersonCutout& cutout, std::shared_ptr<WalkPath> path, std::uint64_t seed)
      : Actor(id), path_(std::move(path)) {
    height_ = 1.62 + 0.2 * uniform01(mix64(seed));
    width_ = height_ * cutout.image.cols / cutout.image.rows;
    auto t = std::make_shared<Texture>(cutout.image, width_, height_, cutout.alpha);
    t->tiled = false;
    texture_ = t;
  }

  void emit(double t, const V3& viewer, std::vector<Quad>& out) const override {
    const Eigen::Vector2d xy = path_->positionSeenFrom(t, viewer.head<2>());
    // Face the camera (turning about the vertical only), so the photo is always seen from the front.
    Eigen::Vector2d to_viewer = Eigen::Vector2d(viewer.x(), viewer.y()) - xy;
    if (to_viewer.norm() < 1e-6) to_viewer = Eigen::Vector2d(0, -1);
    to_viewer.normalize();
    const V3 right(-to_viewer.y(), to_viewer.x(), 0);  // left-to-right as seen from the camera
    const double bob = path_->moving(t) ? 0.02 * std::abs(std::sin(M_PI * path_->distance(t) / 0.65)) : 0.0;
    const V3 base(xy.x(), xy.y(), bob);
    out.push_back({base - 0.5 * width_ * right, width_ * right, V3(0, 0, height_), texture_, id_});
  }

  V3 displacement(double t, double dt) const override {
    const Eigen::Vector2d d = path_->position(t + dt) - path_->position(t);
    return V3(d.x(), d.y(), 0);
  }

 private:
  std::shared_ptr<WalkPath> path_;
  TexturePtr texture_;
  double width_, height_;
};

}  // namespace

std::vector<std::unique_ptr<Actor>> makeActors(const Scene& scene, const ActorOptions& o, double start_time,
                                               double duration, std::uint64_t seed,
                                               const std::vector<PersonCutout>& cutouts, int* used_billboards) {
  if (o.behaviour != "walking" && o.behaviour != "sitting" && o.behaviour != "none")
    throw std::invalid_argument("unknown actor behaviour '" + o.behaviour + "' (expected walking, sitting or none)");
  if (o.kind != "articulated" && o.kind != "billboard" && o.kind != "mixed" && o.kind != "photo")
    throw std::invalid_argument("unknown actor kind '" + o.kind +
                                "' (expected articulated, billboard, mixed or photo)");
  WalkStyle walk = o.walk;
  walk.camera_xy = scene.camera_position.head<2>();
  walk.camera_dir = (scene.look_at - scene.camera_position).head<2>().normalized();
  if (o.count < 0 || o.count > 8) throw std::invalid_argument("actor count must be between 0 and 8");
  std::vector<std::unique_ptr<Actor>> actors;
  int billboards = 0;
  if (o.behaviour == "none") {
    if (used_billboards) *used_billboards = 0;
    return actors;
  }
  for (int k = 0; k < o.count; ++k) {
    const int id = k + 1;
    const std::uint64_t s = hash3(seed, 0xAC7, k);
    if (o.behaviour == "sitting") {
      const V3 seat = scene.seats[k % scene.seats.size()] + V3(0.6 * (k / scene.seats.size()), 0, 0);
      actors.push_back(std::make_unique<ArticulatedPerson>(id, s, nullptr, &seat));
      continue;
    }
    auto path = walk.realistic
                    ? std::make_shared<WalkPath>(WalkPath::realistic(scene.walk_area, walk, duration, start_time, k, s))
                    : std::make_shared<WalkPath>(scene.walk_area, duration, start_time, k % 2 == 0, s);
    const bool billboard = !cutouts.empty() && (o.kind == "billboard" || (o.kind == "mixed" && k % 2 == 1));
    if (!cutouts.empty() && o.kind == "photo") {
      // Each walker a different photo (and, with variety, a different variant of it).
      const std::size_t pick =
          (k + static_cast<std::size_t>(uniform01(hash3(seed, 0x9C07, 0)) * cutouts.size())) % cutouts.size();
      actors.push_back(makePhotoPerson(id, cutouts[pick], path, s, o.photo));
      ++billboards;
    } else if (billboard) {
      actors.push_back(std::make_unique<BillboardPerson>(id, cutouts[k % cutouts.size()], path, s));
      ++billboards;
    } else {
      actors.push_back(std::make_unique<ArticulatedPerson>(id, s, path, nullptr));
    }
  }
  if (used_billboards) *used_billboards = billboards;
  return actors;
}

}  // namespace ilslam::sim
