// Scenes of the harder presets: an open-plan lab (a far wall beyond the Kinect's range, a wall of windows with a
// distant view) and a long corridor (doors, notice boards, its far end beyond range). With a PhotoLibrary their
// posters, window views and surface detail come from photographs; without one they are procedural.
#include <cmath>
#include <opencv2/imgproc.hpp>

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
                  : textures::fractalNoise(std::max(w, h), seed, {0.75f, 0.7f, 0.6f}, {1.0f, 0.97f, 0.9f}, 8, 5,
                                           0.6)(cv::Rect(0, 0, w, h))
                        .clone();
  }
};

// A wall with window openings (u ranges along the wall, between sill and head height), and the view outside:
// one bright photo quad `view_distance` behind the wall, far beyond the depth range, so no depth there.
void windowWall(Scene& s, const Wall& w, const std::vector<std::pair<double, double>>& windows, double sill,
                double head, const TexturePtr& wall_tex, const TexturePtr& frame, const Look& look, std::uint64_t seed,
                double view_distance) {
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
    paint_tex.push_back(tex(
        look.detail(paint(256, seed + 3 + k, {0.78f, 0.80f - 0.03f * k, 0.84f}, 0.1), seed + 3 + k, 0.06), 2.0, 2.0));
  for (int k : {0, 1, 2})
    s.quads.push_back({W[k].corner, W[k].width * W[k].right, W[k].height * W[k].up, paint_tex[k]});
  auto metal = tex(fractalNoise(128, seed + 8, {0.25f, 0.25f, 0.27f}, {0.40f, 0.40f, 0.42f}, 8, 3, 0.5), 0.3, 0.3);
  auto frame = tex(fractalNoise(128, seed + 10, {0.85f, 0.85f, 0.85f}, {0.95f, 0.95f, 0.95f}, 4, 2, 0.5), 0.5, 0.5);
  auto top =
      tex(look.detail(wood(512, seed + 7, {0.25f, 0.35f, 0.45f}, {0.5f, 0.62f, 0.75f}), seed + 7, 0.1), 0.8, 0.8);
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
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.5, 0.9, 1.6, 1.4,
           tex(look.view(480, 420, seed + 21), 1.6, 1.4, false));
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

namespace {

// A monitor on a desk at (x, y), its screen facing -y (toward = -1) or +y (toward = +1): stand, case, screen.
void addMonitor(Scene& s, double x, double y, double toward, const TexturePtr& metal, const TexturePtr& screen) {
  const double top = 0.76;
  addBox(s.quads, V3(x, y - 0.04 * toward, top + 0.1), V3(0.06, 0.06, 0.2), 0, metal);
  addBox(s.quads, V3(x, y - 0.04 * toward, top + 0.005), V3(0.25, 0.2, 0.01), 0, metal);
  std::vector<TexturePtr> faces(6, metal);
  faces[toward < 0 ? 3 : 2] = nullptr;  // the screen's side
  addBox(s.quads, V3(x, y, top + 0.38), V3(0.58, 0.04, 0.37), 0, faces);
  const double face_y = y + 0.022 * toward;
  if (toward < 0) s.quads.push_back({V3(x - 0.275, face_y, top + 0.21), V3(0.55, 0, 0), V3(0, 0, 0.34), screen});
  else s.quads.push_back({V3(x + 0.275, face_y, top + 0.21), V3(-0.55, 0, 0), V3(0, 0, 0.34), screen});
  s.quads.back().ir_return = 0.35f;
}

// An office chair with its back towards -y (toward = -1: the sitter faces +y) or +y.
void addChairFacing(Scene& s, const V3& seat, double toward, const TexturePtr& cloth, const TexturePtr& metal) {
  addBox(s.quads, seat + V3(0, 0, -0.04), V3(0.46, 0.44, 0.07), 0, cloth);
  addBox(s.quads, seat + V3(0, 0.21 * toward, 0.3), V3(0.44, 0.05, 0.5), 0, cloth);
  addBox(s.quads, V3(seat.x(), seat.y(), (seat.z() - 0.08) / 2), V3(0.05, 0.05, seat.z() - 0.08), 0, metal);
  for (double yaw : {0.6, -0.6}) addBox(s.quads, V3(seat.x(), seat.y(), 0.03), V3(0.55, 0.08, 0.04), yaw, metal);
}

}  // namespace

// Two desks pushed together, seen from a camera walking around them at 0.2-1.6 m from their edges: the path of
// the real fr2/desk recording, in the frame of its ground truth (z up, floor at z = 0), so the trajectory is used
// as it is. Where the desks stand was chosen from that path (docs/sim.md "The desk scene"): its optical axes hit
// the desk-top height in x 0.3..2.3, y -1.7..0.3 (5-95 %), around (1.3, -0.7); the footprint x 0.5..2.2,
// y -1.45..0.05 fills 19-40 % of the view (5-75 %) and keeps the camera 0.22 m or more outside it. The room
// (x -1.3..4.1, y -3.8..1.8) leaves 0.7-0.8 m around the path for shelves and cabinets along the walls: what the
// top of the image sees across the desks, 2.5-4.5 m away.
Scene makeDesk(std::uint64_t seed, const PhotoLibrary* photos) {
  using namespace textures;
  const Look look{photos};
  Scene s;
  s.name = "desk";
  const double x0 = -1.3, x1 = 4.1, y0 = -3.8, y1 = 1.8, H = 2.9;
  const std::vector<TexturePtr> walls{
      tex(look.detail(paint(256, seed + 3, {0.80f, 0.82f, 0.84f}, 0.10), seed + 3, 0.06), 2.0, 2.0),
      tex(look.detail(paint(256, seed + 4, {0.72f, 0.80f, 0.84f}, 0.10), seed + 4, 0.06), 2.0, 2.0),
      tex(look.detail(paint(256, seed + 5, {0.78f, 0.82f, 0.78f}, 0.10), seed + 5, 0.06), 2.0, 2.0),
      tex(look.detail(paint(256, seed + 6, {0.74f, 0.78f, 0.86f}, 0.10), seed + 6, 0.06), 2.0, 2.0)};
  addRoom(s, tex(look.detail(carpet(512, seed + 1, {0.40f, 0.38f, 0.36f}), seed + 1, 0.2), 1.2, 1.2),
          tex(ceilingTiles(512, seed + 2), 1.2, 1.2), walls, x0, x1, y0, y1, H);
  const auto W = roomWalls(x0, x1, y0, y1, H);
  auto metal = tex(fractalNoise(128, seed + 8, {0.25f, 0.25f, 0.27f}, {0.40f, 0.40f, 0.42f}, 8, 3, 0.5), 0.3, 0.3);
  auto top =
      tex(look.detail(wood(512, seed + 7, {0.22f, 0.35f, 0.52f}, {0.45f, 0.62f, 0.80f}), seed + 7, 0.12), 0.8, 0.8);
  auto dark_wood = tex(wood(256, seed + 9, {0.10f, 0.16f, 0.25f}, {0.22f, 0.32f, 0.45f}), 0.6, 0.6);
  auto frame = tex(fractalNoise(128, seed + 10, {0.85f, 0.85f, 0.85f}, {0.95f, 0.95f, 0.95f}, 4, 2, 0.5), 0.5, 0.5);
  auto card = tex(cardboard(256, seed + 60), 0.45, 0.45);
  auto cloth = tex(fabric(256, seed + 61, {0.20f, 0.24f, 0.36f}), 0.3, 0.3);
  auto poster = [&](double w, double h, std::uint64_t sd) {
    return tex(look.poster(static_cast<int>(400 * w), static_cast<int>(400 * h), sd), w, h, false);
  };
  cv::Mat drawers = fractalNoise(256, seed + 20, {0.55f, 0.62f, 0.66f}, {0.70f, 0.76f, 0.80f}, 4, 3, 0.5);
  for (int k = 1; k < 4; ++k) cv::line(drawers, {0, k * 64}, {256, k * 64}, cv::Scalar(60, 60, 60), 2);
  for (int k = 0; k < 4; ++k)
    cv::rectangle(drawers, {108, k * 64 + 26}, {148, k * 64 + 34}, cv::Scalar(40, 40, 40), -1);
  auto laminate = tex(fractalNoise(128, seed + 21, {0.55f, 0.62f, 0.66f}, {0.70f, 0.76f, 0.80f}, 4, 3, 0.5), 0.5, 0.5);

  // The two desks (top at 0.75 m): A on the -y side (its user sits at -y), B on the +y side.
  addDesk(s, V3(1.35, -1.075, 0), 1.7, 0.75, top, metal);
  addDesk(s, V3(1.35, -0.325, 0), 1.7, 0.75, top, metal);
  addMonitor(s, 1.1, -0.86, -1, metal, tex(screen(480, 300, seed + 30), 0.55, 0.34, false));
  addMonitor(s, 1.6, -0.54, 1, metal, tex(screen(480, 300, seed + 31), 0.55, 0.34, false));
  auto keyboard_top = tex(keyboard(450, 150), 0.45, 0.15, false);
  addBox(s.quads, V3(1.1, -1.2, 0.765), V3(0.45, 0.15, 0.02), 0, {metal, metal, metal, metal, keyboard_top, metal});
  addBox(s.quads, V3(1.6, -0.2, 0.765), V3(0.45, 0.15, 0.02), M_PI, {metal, metal, metal, metal, keyboard_top, metal});
  // Papers, books, a mug, a phone, boxes, files, a lamp and a plant: clutter at every side of the desks.
  auto page = [&](double x, double y, std::uint64_t sd) {
    s.quads.push_back(
        {V3(x, y, 0.7615), V3(0.21, 0, 0), V3(0, 0.297, 0),
         tex(textPage(210, 297, sd, {0.95f, 0.95f, 0.95f}, {0.1f, 0.1f, 0.1f}, 0.3), 0.21, 0.297, false)});
  };
  page(1.5, -1.42, seed + 40);
  page(1.75, -1.35, seed + 41);
  page(0.95, -0.3, seed + 42);
  auto books = [&](const V3& c, double yaw, std::uint64_t sd) {
    addBox(s.quads, c, V3(0.25, 0.32, 0.08), yaw,
           {tex(bookSpines(200, 64, sd), 0.25, 0.08, false), dark_wood, dark_wood,
            tex(bookSpines(200, 64, sd + 1), 0.25, 0.08, false), poster(0.25, 0.32, sd + 2), dark_wood});
  };
  books(V3(0.72, -1.0, 0.79), 0.2, seed + 50);
  books(V3(2.0, -0.45, 0.79), -0.3, seed + 53);
  books(V3(2.02, -0.47, 0.87), 0.1, seed + 56);
  addBox(s.quads, V3(1.55, -0.98, 0.8), V3(0.08, 0.08, 0.1), 0,
         {laminate, laminate, poster(0.08, 0.1, seed + 59), laminate, laminate, laminate});
  addBox(s.quads, V3(1.95, -1.2, 0.78), V3(0.2, 0.18, 0.06), 0.4,
         {metal, metal, metal, metal, tex(keyboard(200, 180), 0.2, 0.18, false), metal});
  addBox(s.quads, V3(2.0, -0.95, 0.86), V3(0.3, 0.25, 0.2), 0.15, card);
  addBox(s.quads, V3(0.85, -0.22, 0.87), V3(0.3, 0.22, 0.22), 0,
         {laminate, laminate, tex(bookSpines(300, 220, seed + 62), 0.3, 0.22, false),
          tex(bookSpines(300, 220, seed + 63), 0.3, 0.22, false), laminate, laminate});
  addBox(s.quads, V3(0.65, -0.6, 0.95), V3(0.03, 0.03, 0.4), 0, metal);    // lamp pole
  addBox(s.quads, V3(0.72, -0.6, 1.15), V3(0.2, 0.12, 0.08), 0.3, frame);  // lamp head
  addBox(s.quads, V3(2.08, -0.08, 0.83), V3(0.14, 0.14, 0.16), 0, card);   // plant pot
  addBox(s.quads, V3(2.08, -0.08, 1.0), V3(0.26, 0.26, 0.18), 0.5,
         tex(fabric(128, seed + 64, {0.15f, 0.40f, 0.18f}), 0.1, 0.1));
  // Chairs: A's user at -y, B's at +y (their backs away from the desks).
  addChairFacing(s, V3(1.0, -1.8, 0.47), -1, cloth, metal);
  addChairFacing(s, V3(1.75, 0.5, 0.47), 1, cloth, metal);
  s.seats = {V3(1.0, -1.8, 0.47), V3(1.75, 0.5, 0.47)};
  // A rug under the desks: large-scale pattern on the floor around them.
  s.quads.push_back({V3(0.1, -2.0, 0.003), V3(2.5, 0, 0), V3(0, 2.6, 0), poster(2.5, 2.6, seed + 65)});

  // Along the walls, 0.3-0.45 m deep (what the camera sees across the desks).
  // Far wall (+y): bookshelf, cabinet, whiteboard, posters.
  const Wall& far = W[0];
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.4, 0.1, 1.8, 1.7,
           tex(bookSpines(720, 680, seed + 70), 1.8, 1.7, false), 0.35);
  for (double h : {0.1, 0.65, 1.2, 1.8})
    addBox(s.quads, far.corner + 1.3 * far.right + h * far.up + 0.2 * far.inward, V3(1.85, 0.4, 0.025), 0, dark_wood);
  addBox(s.quads, V3(1.9, y1 - 0.25, 0.45), V3(0.7, 0.5, 0.9), 0,
         {laminate, laminate, laminate, tex(drawers, 0.7, 0.9, false), laminate, laminate});
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 3.5, 1.0, 1.5, 1.0,
           tex(textPage(750, 500, seed + 71, {0.96f, 0.96f, 0.96f}, {0.5f, 0.2f, 0.1f}, 0.9), 1.5, 1.0, false));
  addFrame(s.quads, far, 3.5, 1.0, 1.5, 1.0, 0.03, 0.03, metal, true);
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 2.7, 1.2, 0.6, 0.8, poster(0.6, 0.8, seed + 72));
  // Right wall (+x): cabinets with posters above, a window.
  const Wall& right = W[3];
  for (int k = 0; k < 3; ++k) {
    addBox(s.quads, V3(x1 - 0.22, y1 - 0.8 - 0.9 * k, 0.55), V3(0.44, 0.85, 1.1), 0,
           {laminate, tex(drawers, 0.85, 1.1, false), laminate, laminate, laminate, laminate});
    wallQuad(s.quads, right.corner, right.right, right.up, right.inward, 0.4 + 0.9 * k, 1.35, 0.7, 0.9,
             poster(0.7, 0.9, seed + 73 + k));
  }
  wallQuad(s.quads, right.corner, right.right, right.up, right.inward, 3.3, 1.0, 1.4, 1.3,
           tex(look.view(448, 416, seed + 76), 1.4, 1.3, false));
  s.quads.back().ir_return = 0.0f;
  if (look.real()) s.quads.back().emission = 1.1f;
  addFrame(s.quads, right, 3.3, 1.0, 1.4, 1.3, 0.06, 0.08, frame, true);
  addBox(s.quads, V3(x1 - 0.25, y0 + 0.6, 0.35), V3(0.5, 0.5, 0.7), 0.2, card);
  addBox(s.quads, V3(x1 - 0.3, y0 + 0.65, 0.85), V3(0.4, 0.4, 0.3), -0.1, card);
  // Back wall (-y): a bookshelf, a printer on a low cabinet, posters.
  const Wall& back = W[1];
  wallQuad(s.quads, back.corner, back.right, back.up, back.inward, 0.9, 0.1, 1.6, 1.6,
           tex(bookSpines(640, 640, seed + 80), 1.6, 1.6, false), 0.35);
  for (double h : {0.1, 0.9, 1.7})
    addBox(s.quads, back.corner + 1.7 * back.right + h * back.up + 0.2 * back.inward, V3(1.65, 0.4, 0.025), 0,
           dark_wood);
  addBox(s.quads, V3(0.6, y0 + 0.25, 0.35), V3(0.9, 0.5, 0.7), 0,
         {laminate, laminate, tex(drawers, 0.9, 0.7, false), laminate, laminate, laminate});
  addBox(s.quads, V3(0.6, y0 + 0.25, 0.85), V3(0.5, 0.4, 0.3), 0,
         {metal, metal, tex(keyboard(300, 180), 0.5, 0.3, false), metal, laminate, metal});
  for (int k = 0; k < 3; ++k)
    wallQuad(s.quads, back.corner, back.right, back.up, back.inward, 3.1 + 0.8 * k, 1.1 + 0.15 * (k % 2), 0.6, 0.8,
             poster(0.6, 0.8, seed + 81 + k));
  // Left wall (-x): a door, a tall cabinet, posters, boxes.
  const Wall& left = W[2];
  wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 0.6, 0.0, 0.9, 2.05, dark_wood);
  addFrame(s.quads, left, 0.6, 0.0, 0.9, 2.05, 0.07, 0.05, frame, false);
  addBox(s.quads, V3(x0 + 0.25, -1.6, 0.9), V3(0.5, 0.8, 1.8), 0,
         {tex(drawers, 0.8, 1.8, false), laminate, laminate, laminate, laminate, laminate});
  for (int k = 0; k < 3; ++k)
    wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 3.0 + 0.85 * k, 1.1, 0.65, 0.85,
             poster(0.65, 0.85, seed + 85 + k));
  addBox(s.quads, V3(x0 + 0.3, 0.3, 0.4), V3(0.6, 0.6, 0.8), 0,
         {tex(bookSpines(480, 640, seed + 88), 0.6, 0.8, false), laminate, laminate, laminate, laminate, laminate});
  addBox(s.quads, V3(x0 + 0.3, 1.2, 0.2), V3(0.45, 0.4, 0.4), 0.3, card);
  addSkirting(s.quads, W,
              tex(fractalNoise(64, seed + 11, {0.18f, 0.18f, 0.18f}, {0.26f, 0.26f, 0.26f}, 4, 2, 0.5), 0.5, 0.5));

  s.lights = {
      {V3(0.0, -2.0, 2.8), 0.45}, {V3(2.6, -2.0, 2.8), 0.45}, {V3(0.0, 0.6, 2.8), 0.45}, {V3(2.6, 0.6, 2.8), 0.45}};
  s.ambient = 0.42;
  // The first pose of fr2/desk (for synthetic motions; the real path is used in this frame as it is).
  s.camera_position = V3(-0.1357, -1.4217, 1.4764);
  s.look_at = V3(1.33, -1.16, 0.75);
  s.walk_area = {-0.9, 3.6, 1.1, 1.3};
  s.turn_position = V3(1.35, -2.6, 1.35);
  return s;
}

}  // namespace ilslam::sim
