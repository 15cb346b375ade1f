// Scenes of the harder presets: an open-plan lab (a far wall beyond the Kinect's range, a wall of windows with a
// distant view) and a long corridor (doors, notice boards, its far end beyond range). With a PhotoLibrary their
// posters, window views and surface detail come from photographs; without one they are procedural.
#include <cmath>

#include "sim/photo_textures.hpp"
#include "sim/random.hpp"
#include "sim/scene_parts.hpp"

namespace ilslam::sim {
namespace {

using V3 = Eigen::Vector3d;
using namespace parts;

// Texture helpers that use photos when there are any.
struct Look {
  const PhotoLibrary* photos;
  bool real() const { return photos && !photos->empty(); }
  cv::Mat poster(int w, int h, std::uint64_t seed) const {
    return real() ? photos->poster(w, h, seed) : textures::poster(w, h, seed);
  }
  cv::Mat detail(const cv::Mat& base, std::uint64_t seed, double amount) const {
    return real() ? photos->detail(base, seed + 1000, amount) : base;
  }
  cv::Mat view(int w, int h, std::uint64_t seed) const {
    return real() ? photos->view(w, h, seed)
                  : textures::fractalNoise(std::max(w, h), seed, {0.75f, 0.7f, 0.6f}, {1.0f, 0.97f, 0.9f}, 8, 5, 0.6)(
                        cv::Rect(0, 0, w, h)).clone();
  }
};

// A wall with window openings (u ranges along the wall, between sill and head height), and the view outside:
// one bright photo quad `view_distance` behind the wall, far beyond the depth range, so no depth there.
void windowWall(Scene& s, const Wall& w, const std::vector<std::pair<double, double>>& windows, double sill,
                double head, const TexturePtr& wall_tex, const TexturePtr& frame, const Look& look,
                std::uint64_t seed, double view_distance) {
  auto piece = [&](double u0, double v0, double u1, double v1) {
    if (u1 - u0 > 1e-6 && v1 - v0 > 1e-6)
      s.quads.push_back({w.corner + u0 * w.right + v0 * w.up, (u1 - u0) * w.right, (v1 - v0) * w.up, wall_tex});
  };
  piece(0, 0, w.width, sill);
  piece(0, head, w.width, w.height);
  double u = 0;
  for (const auto& [start, width] : windows) {
    piece(u, sill, start, head);
    addFrame(s.quads, w, start, sill, width, head - sill, 0.06, 0.1, frame, true);
    // mullion: a strong vertical edge with depth in front of the view
    addBox(s.quads, w.corner + (start + width / 2) * w.right + 0.5 * (sill + head) * w.up + 0.03 * w.inward,
           V3(0.05, 0.06, head - sill), std::atan2(w.right.y(), w.right.x()), frame);
    u = start + width;
  }
  piece(u, sill, w.width, head);
  // The view: wide and tall enough to fill every opening from anywhere in the room.
  const double span = 3.0 * w.width + 2.0 * view_distance;
  const V3 o = w.corner - view_distance * w.inward - 0.5 * (span - w.width) * w.right - 0.4 * view_distance * w.up;
  s.quads.push_back({o, span * w.right, 0.45 * span * w.up, tex(look.view(1024, 460, seed), span, 0.45 * span, false)});
  s.quads.back().emission = 1.15f;
  s.quads.back().ir_return = 0.0f;
}

void addMonitorDesk(Scene& s, const V3& c, double yaw_sign, const TexturePtr& top, const TexturePtr& metal,
                    const Look& look, std::uint64_t seed) {
  addDesk(s, c, 1.4, 0.8, top, metal);
  const double dy = 0.15 * yaw_sign;
  addBox(s.quads, V3(c.x(), c.y() + dy, 0.76 + 0.38), V3(0.58, 0.04, 0.37), 0, metal);
  s.quads.push_back({V3(c.x() - 0.275, c.y() + dy - 0.022 * yaw_sign, 0.76 + 0.21), V3(0.55, 0, 0), V3(0, 0, 0.34),
                     tex(textures::screen(480, 300, seed), 0.55, 0.34, false)});
  s.quads.back().ir_return = 0.35f;
  addBox(s.quads, V3(c.x() + 0.45, c.y() - 0.1 * yaw_sign, 0.80), V3(0.25, 0.32, 0.08), 0.3,
         tex(look.poster(250, 320, seed + 7), 0.25, 0.32, false));
}

}  // namespace

Scene makeLab(std::uint64_t seed, const PhotoLibrary* photos) {
  using namespace textures;
  const Look look{photos};
  Scene s;
  s.name = "lab";
  const double x0 = -3.5, x1 = 3.5, y0 = -5.0, y1 = 7.0, H = 3.0;
  s.quads.push_back({V3(x0, y0, 0), V3(x1 - x0, 0, 0), V3(0, y1 - y0, 0),
                     tex(look.detail(carpet(512, seed + 1, {0.36f, 0.40f, 0.44f}), seed + 1, 0.15), 1.2, 1.2)});
  s.quads.push_back({V3(x0, y0, H), V3(x1 - x0, 0, 0), V3(0, y1 - y0, 0), tex(ceilingTiles(512, seed + 2), 1.2, 1.2)});
  const auto W = roomWalls(x0, x1, y0, y1, H);
  std::vector<TexturePtr> paint_tex;
  for (int k = 0; k < 4; ++k)
    paint_tex.push_back(tex(look.detail(paint(256, seed + 3 + k, {0.78f, 0.80f - 0.03f * k, 0.84f}, 0.1), seed + 3 + k, 0.06), 2.0, 2.0));
  for (int k : {0, 1, 2}) s.quads.push_back({W[k].corner, W[k].width * W[k].right, W[k].height * W[k].up, paint_tex[k]});
  auto metal = tex(fractalNoise(128, seed + 8, {0.25f, 0.25f, 0.27f}, {0.40f, 0.40f, 0.42f}, 8, 3, 0.5), 0.3, 0.3);
  auto frame = tex(fractalNoise(128, seed + 10, {0.85f, 0.85f, 0.85f}, {0.95f, 0.95f, 0.95f}, 4, 2, 0.5), 0.5, 0.5);
  auto top = tex(look.detail(wood(512, seed + 7, {0.25f, 0.35f, 0.45f}, {0.5f, 0.62f, 0.75f}), seed + 7, 0.1), 0.8, 0.8);
  // Right wall (+x): three large windows with the distant view outside.
  windowWall(s, W[3], {{1.2, 1.8}, {4.6, 1.8}, {8.0, 1.8}}, 0.85, 2.45, paint_tex[3], frame, look, seed + 20, 14.0);
  // Far wall (9 m from the start: no depth), posters and a whiteboard.
  const Wall& far = W[0];
  for (int k = 0; k < 4; ++k)
    wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.5 + 1.7 * k, 1.1, 1.0, 1.3,
             tex(look.poster(400, 520, seed + 30 + k), 1.0, 1.3, false));
  // Left wall: bookshelves and posters (the shelves also give depth when the camera turns).
  const Wall& left = W[2];
  for (int k = 0; k < 3; ++k) {
    wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 6.5 + 1.5 * k, 0.3, 1.3, 1.6,
             tex(bookSpines(520, 640, seed + 40 + k), 1.3, 1.6, false), 0.3);
    wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 1.0 + 1.6 * k, 1.2, 0.9, 1.1,
             tex(look.poster(360, 440, seed + 45 + k), 0.9, 1.1, false));
  }
  const Wall& back = W[1];
  for (int k = 0; k < 3; ++k)
    wallQuad(s.quads, back.corner, back.right, back.up, back.inward, 1.0 + 2.0 * k, 1.1, 1.0, 1.2,
             tex(look.poster(400, 480, seed + 50 + k), 1.0, 1.2, false));
  addSkirting(s.quads, {W[0], W[1], W[2]},
              tex(fractalNoise(64, seed + 11, {0.18f, 0.18f, 0.18f}, {0.26f, 0.26f, 0.26f}, 4, 2, 0.5), 0.5, 0.5));
  // Rows of desks facing each other, with monitors, chairs and boxes.
  auto cloth = tex(fabric(256, seed + 61, {0.22f, 0.25f, 0.38f}), 0.3, 0.3);
  auto card = tex(cardboard(256, seed + 60), 0.45, 0.45);
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 2; ++col) {
      const V3 c(col == 0 ? -1.3 : 1.3, 0.2 + 2.4 * row, 0);
      addMonitorDesk(s, c, 1.0, top, metal, look, seed + 70 + 2 * row + col);
      const V3 seat(c.x(), c.y() - 0.7, 0.47);
      if (row == 0) s.seats.push_back(seat);
      addChair(s, seat + V3(0, 0.05, 0), cloth, metal);
    }
  addBox(s.quads, V3(-2.9, 1.0, 0.2), V3(0.4, 0.4, 0.4), 0.3, card);
  addBox(s.quads, V3(2.8, -1.5, 0.25), V3(0.5, 0.4, 0.5), -0.2, card);
  s.lights = {{V3(-1.5, -1.0, 2.9), 0.5}, {V3(1.5, 1.5, 2.9), 0.5}, {V3(0.0, 4.5, 2.9), 0.5}, {V3(0, -3.5, 2.9), 0.35}};
  s.ambient = 0.42;
  s.camera_position = V3(0.0, -2.0, 1.35);
  s.look_at = V3(0.0, 2.5, 0.9);
  s.walk_area = {-2.2, 2.2, -0.85, -0.35};
  s.turn_position = V3(1.2, 4.8, 1.35);
  return s;
}

Scene makeCorridor(std::uint64_t seed, const PhotoLibrary* photos) {
  using namespace textures;
  const Look look{photos};
  Scene s;
  s.name = "corridor";
  const double x0 = -1.3, x1 = 1.3, y0 = -3.0, y1 = 15.0, H = 2.7;
  const std::vector<TexturePtr> walls{
      tex(look.detail(paint(256, seed + 3, {0.74f, 0.82f, 0.86f}, 0.1), seed + 3, 0.06), 2.0, 2.0),
      tex(look.detail(paint(256, seed + 4, {0.80f, 0.82f, 0.84f}, 0.1), seed + 4, 0.06), 2.0, 2.0)};
  addRoom(s, tex(look.detail(carpet(512, seed + 1, {0.30f, 0.34f, 0.40f}), seed + 1, 0.2), 1.0, 1.0),
          tex(ceilingTiles(512, seed + 2), 1.2, 1.2), walls, x0, x1, y0, y1, H);
  const auto W = roomWalls(x0, x1, y0, y1, H);
  auto frame = tex(paint(64, seed + 5, {0.25f, 0.22f, 0.20f}, 0.02), 0.5, 0.5);
  auto door = tex(wood(256, seed + 9, {0.15f, 0.22f, 0.32f}, {0.28f, 0.38f, 0.52f}), 0.9, 0.9);
  Rng rng(seed + 77);
  // Doors and notice boards alternate along both side walls; the far end (17 m away) is beyond range.
  for (int side : {2, 3}) {
    const Wall& w = W[side];
    for (double u = 1.0 + 1.3 * (side - 2); u < w.width - 1.5; u += 3.2) {
      wallQuad(s.quads, w.corner, w.right, w.up, w.inward, u, 0.0, 0.9, 2.05, door);
      addFrame(s.quads, w, u, 0.0, 0.9, 2.05, 0.07, 0.05, frame, false);
      const double pw = rng.uniform(0.6, 1.0), ph = rng.uniform(0.6, 1.0);
      wallQuad(s.quads, w.corner, w.right, w.up, w.inward, u + 1.4, 1.0, pw, ph,
               tex(look.poster(static_cast<int>(400 * pw), static_cast<int>(400 * ph), rng.next()), pw, ph, false));
    }
  }
  // A window at the far end.
  const Wall& far = W[0];
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.5, 0.9, 1.6, 1.4, tex(look.view(480, 420, seed + 21), 1.6, 1.4, false));
  s.quads.back().emission = 1.1f;
  s.quads.back().ir_return = 0.0f;
  addSkirting(s.quads, W, tex(paint(64, seed + 9, {0.20f, 0.20f, 0.20f}, 0.02), 0.5, 0.5));
  for (int k = 0; k < 6; ++k) s.lights.push_back({V3(0, -1.0 + 3.0 * k, 2.65), 0.45});
  s.ambient = 0.4;
  s.camera_position = V3(0.0, -2.2, 1.35);
  s.look_at = V3(0.0, 6.0, 1.1);
  s.walk_area = {-1.0, 1.0, -0.6, 0.6};
  s.seats = {V3(-0.7, 3.0, 0.47), V3(0.7, 4.0, 0.47)};
  s.turn_position = V3(0.0, 6.0, 1.35);
  return s;
}

}  // namespace ilslam::sim
