#include "sim/photo_people.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/random.hpp"

namespace ilslam::sim {

using V3 = Eigen::Vector3d;

cv::Mat recolourClothes(const cv::Mat& image, const cv::Mat& alpha, int hue_shift, double gain) {
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x) {
      if (alpha.at<uint8_t>(y, x) < 128) continue;
      cv::Vec3b& p = hsv.at<cv::Vec3b>(y, x);
      // Skin: orange-red hues with moderate saturation (keep faces and hands as photographed).
      const bool skin = (p[0] <= 25 || p[0] >= 170) && p[1] >= 40 && p[1] <= 170 && p[2] >= 70;
      if (skin) continue;
      if (p[1] >= 50) p[0] = static_cast<uint8_t>((p[0] + hue_shift) % 180);
      p[2] = cv::saturate_cast<uint8_t>(p[2] * gain);
    }
  cv::Mat out;
  cv::cvtColor(hsv, out, cv::COLOR_HSV2BGR);
  return out;
}

namespace {

// One rectangle of the cut-out photo: columns [u0, u1) and rows [v0, v1) as fractions (v from the bottom).
struct Piece {
  TexturePtr texture;
  double u0, u1, v0, v1;
  int leg = 0;       // -1 / +1: a leg (swings with the gait); 0: the upper body
  double bulge = 0;  // m nearer to the viewer than the body's edges
};

class PhotoPerson : public Actor {
 public:
  PhotoPerson(int id, const PersonCutout& c, std::shared_ptr<WalkPath> path, std::uint64_t seed,
              const PhotoPeopleStyle& st)
      : Actor(id), path_(std::move(path)), style_(st), phase_(6.283 * uniform01(hash3(seed, 0x9A5E, 0))) {
    cv::Mat img = c.image.clone(), alpha = c.alpha.clone();
    Rng rng(hash3(seed, 0x7A21, 1));
    if (st.variety) {
      if (rng.uniform() < 0.5) {
        cv::flip(img, img, 1);
        cv::flip(alpha, alpha, 1);
      }
      img = recolourClothes(img, alpha, rng.integer(0, 179), rng.uniform(0.75, 1.25));
      height_ = rng.uniform(1.55, 1.9);
    } else {
      height_ = 1.62 + 0.2 * uniform01(mix64(seed));
    }
    width_ = height_ * img.cols / img.rows;
    cutPieces(img, alpha);
  }

  void emit(double t, const V3& viewer, std::vector<Quad>& out) const override {
    const Eigen::Vector2d xy = path_->positionSeenFrom(t, viewer.head<2>());
    Eigen::Vector2d to_viewer = viewer.head<2>() - xy;
    if (to_viewer.norm() < 1e-6) to_viewer = Eigen::Vector2d(0, -1);
    to_viewer.normalize();
    const double h = path_->heading(t);
    const Eigen::Vector2d walk(std::cos(h), std::sin(h));
    const Eigen::Vector2d n = style_.body ? facing(to_viewer, walk) : to_viewer;
    const V3 right(-n.y(), n.x(), 0), up(0, 0, 1);
    const V3 towards_viewer = n.dot(to_viewer) >= 0 ? V3(n.x(), n.y(), 0) : V3(-n.x(), -n.y(), 0);
    const V3 forward(walk.x(), walk.y(), 0);
    const bool moving = path_->moving(t);
    const double bob = moving ? 0.02 * std::abs(std::sin(M_PI * path_->distance(t) / 0.65)) : 0.0;
    const double swing = moving && style_.body ? 0.35 * std::sin(2 * M_PI * path_->distance(t) / 1.3 + phase_) : 0.0;
    const V3 base(xy.x(), xy.y(), bob);
    for (const Piece& p : pieces_) {
      const V3 left = base + (p.u0 - 0.5) * width_ * right + p.bulge * towards_viewer;
      const V3 edge_u = (p.u1 - p.u0) * width_ * right;
      const double len = (p.v1 - p.v0) * height_;
      if (p.leg == 0) {
        out.push_back({left + p.v0 * height_ * up, edge_u, len * up, p.texture, id_});
      } else {
        // A leg hangs from the hip and swings forward and back along the walk (left and right in antiphase).
        const double a = p.leg * swing;
        const V3 down = -std::cos(a) * up + std::sin(a) * forward;
        const V3 hip = left + p.v1 * height_ * up;
        out.push_back({hip + len * down, edge_u, -len * down, p.texture, id_});
      }
    }
  }

  V3 displacement(double t, double dt) const override {
    const Eigen::Vector2d d = path_->position(t + dt) - path_->position(t);
    return V3(d.x(), d.y(), 0);
  }

 private:
  // The body's front faces the walking direction (the photo is of the person's front; from behind it shows
  // mirrored, like a back), turned at most max_turn_deg away from the line of sight, so that a person crossing
  // the view is narrower (cos 65 deg = 0.42 of the full width) but never a line.
  Eigen::Vector2d facing(const Eigen::Vector2d& to_viewer, const Eigen::Vector2d& walk) const {
    const double max_turn = style_.max_turn_deg * M_PI / 180;
    double a = std::atan2(to_viewer.x() * walk.y() - to_viewer.y() * walk.x(), to_viewer.dot(walk));
    Eigen::Vector2d ref = to_viewer;
    if (std::abs(a) > M_PI / 2) {  // walking away: seen from behind
      ref = -to_viewer;
      a = a > 0 ? a - M_PI : a + M_PI;
    }
    a = std::clamp(a, -max_turn, max_turn);
    return Eigen::Vector2d(std::cos(a) * ref.x() - std::sin(a) * ref.y(),
                           std::sin(a) * ref.x() + std::cos(a) * ref.y());
  }

  void cutPieces(const cv::Mat& img, const cv::Mat& alpha) {
    const int slabs = style_.body ? std::max(1, style_.slabs) : 1;
    const double hip = style_.body ? 0.47 : 0.0;  // legs: the lower 47 % of a standing person
    auto add = [&](double u0, double u1, double v0, double v1, int leg) {
      const int c0 = static_cast<int>(std::round(u0 * img.cols)), c1 = static_cast<int>(std::round(u1 * img.cols));
      const int r0 = static_cast<int>(std::round((1 - v1) * img.rows)),
                r1 = static_cast<int>(std::round((1 - v0) * img.rows));
      if (c1 - c0 < 1 || r1 - r0 < 1) return;
      const cv::Rect roi(c0, r0, c1 - c0, r1 - r0);
      if (cv::countNonZero(alpha(roi) >= 128) == 0) return;  // nothing of the person here
      auto t = std::make_shared<Texture>(img(roi).clone(), (u1 - u0) * width_, (v1 - v0) * height_, alpha(roi).clone());
      t->tiled = false;
      const double centre = 0.5 * (u0 + u1) - 0.5;  // -0.5 .. 0.5 across the body
      const double bulge = style_.body ? style_.bulge_m * (1.0 - 4.0 * centre * centre) : 0.0;
      pieces_.push_back({t, u0, u1, v0, v1, leg, bulge});
    };
    for (int k = 0; k < slabs; ++k) add(double(k) / slabs, double(k + 1) / slabs, hip, 1.0, 0);
    if (hip > 0) {
      add(0.0, 0.5, 0.0, hip, -1);
      add(0.5, 1.0, 0.0, hip, 1);
    }
  }

  std::shared_ptr<WalkPath> path_;
  PhotoPeopleStyle style_;
  std::vector<Piece> pieces_;
  double phase_, height_ = 1.7, width_ = 0.6;
};

}  // namespace

std::unique_ptr<Actor> makePhotoPerson(int id, const PersonCutout& cutout, std::shared_ptr<WalkPath> path,
                                       std::uint64_t seed, const PhotoPeopleStyle& style) {
  return std::make_unique<PhotoPerson>(id, cutout, std::move(path), seed, style);
}

}  // namespace ilslam::sim
