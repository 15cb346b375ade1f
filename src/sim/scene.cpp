#include "sim/scene.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sim/photo_textures.hpp"
#include "sim/scene_parts.hpp"

namespace ilslam::sim {
namespace parts {

using V3 = Eigen::Vector3d;

TexturePtr tex(const cv::Mat& img, double mu, double mv, bool tiled) {
  auto t = std::make_shared<Texture>(img, mu, mv);
  t->tiled = tiled;
  return t;
}

// A quad on a wall, given in the wall's own 2D coordinates: the wall is the plane through `corner`, spanned by
// unit vectors `right` and `up`, pushed `out` metres towards the room (so it is drawn in front of the wall).
void wallQuad(std::vector<Quad>& q, const V3& corner, const V3& right, const V3& up, const V3& inward, double x,
              double y, double w, double h, TexturePtr t, double out) {
  q.push_back({corner + x * right + y * up + out * inward, w * right, h * up, std::move(t)});
}

// The four walls, seen from inside: `right` runs left-to-right for a viewer facing the wall.
std::vector<Wall> roomWalls(double x0, double x1, double y0, double y1, double h) {
  return {
      {{x0, y1, 0}, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}, x1 - x0, h},   // far wall (+y)
      {{x1, y0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 1, 0}, x1 - x0, h},   // back wall (-y), behind the camera
      {{x0, y0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, y1 - y0, h},    // left wall (-x)
      {{x1, y1, 0}, {0, -1, 0}, {0, 0, 1}, {-1, 0, 0}, y1 - y0, h},  // right wall (+x)
  };
}

// Frame of thin boxes around a rectangular opening on a wall (door or window): strong straight edges.
void addFrame(std::vector<Quad>& q, const Wall& w, double x, double y, double width, double height, double bar,
              double depth, const TexturePtr& t, bool bottom) {
  auto at = [&](double u, double v, double d) { return w.corner + u * w.right + v * w.up + d * w.inward; };
  const double yaw = std::atan2(w.right.y(), w.right.x());
  auto box = [&](double u, double v, double bw, double bh) {
    addBox(q, at(u + bw / 2, v + bh / 2, depth / 2), V3(bw, depth, bh), yaw, t);
  };
  box(x - bar, y, bar, height);                             // left jamb
  box(x + width, y, bar, height);                           // right jamb
  box(x - bar, y + height, width + 2 * bar, bar);           // head
  if (bottom) box(x - bar, y - bar, width + 2 * bar, bar);  // sill
}

void addSkirting(std::vector<Quad>& q, const std::vector<Wall>& walls, const TexturePtr& t) {
  for (const auto& w : walls) {
    const double yaw = std::atan2(w.right.y(), w.right.x());
    addBox(q, w.corner + w.width / 2 * w.right + 0.05 * w.up + 0.01 * w.inward, V3(w.width - 0.02, 0.02, 0.1), yaw, t);
  }
}

void addRoom(Scene& s, const TexturePtr& floor, const TexturePtr& ceiling, const std::vector<TexturePtr>& walls_tex,
             double x0, double x1, double y0, double y1, double h) {
  s.quads.push_back({V3(x0, y0, 0), V3(x1 - x0, 0, 0), V3(0, y1 - y0, 0), floor});
  s.quads.push_back({V3(x0, y0, h), V3(x1 - x0, 0, 0), V3(0, y1 - y0, 0), ceiling});
  const auto walls = roomWalls(x0, x1, y0, y1, h);
  for (std::size_t k = 0; k < walls.size(); ++k)
    s.quads.push_back({walls[k].corner, walls[k].width * walls[k].right, walls[k].height * walls[k].up,
                       walls_tex[k % walls_tex.size()]});
}

void addDesk(Scene& s, const V3& centre, double width, double depth, const TexturePtr& top, const TexturePtr& metal) {
  const double h = 0.75;
  addBox(s.quads, V3(centre.x(), centre.y(), h - 0.015), V3(width, depth, 0.03), 0, top);
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      addBox(s.quads, V3(centre.x() + sx * (width / 2 - 0.05), centre.y() + sy * (depth / 2 - 0.05), (h - 0.03) / 2),
             V3(0.05, 0.05, h - 0.03), 0, metal);
  // modesty panel at the back: a large plane with a strong horizontal edge
  addBox(s.quads, V3(centre.x(), centre.y() + depth / 2 - 0.03, 0.45), V3(width - 0.12, 0.02, 0.5), 0, metal);
}

void addChair(Scene& s, const V3& seat_centre, const TexturePtr& cloth, const TexturePtr& metal) {
  addBox(s.quads, seat_centre + V3(0, 0, -0.04), V3(0.46, 0.44, 0.07), 0, cloth);
  addBox(s.quads, seat_centre + V3(0, -0.21, 0.3), V3(0.44, 0.05, 0.5), 0, cloth);  // back towards the camera
  addBox(s.quads, V3(seat_centre.x(), seat_centre.y(), (seat_centre.z() - 0.08) / 2),
         V3(0.05, 0.05, seat_centre.z() - 0.08), 0, metal);
  addBox(s.quads, V3(seat_centre.x(), seat_centre.y(), 0.03), V3(0.55, 0.08, 0.04), 0.6, metal);
  addBox(s.quads, V3(seat_centre.x(), seat_centre.y(), 0.03), V3(0.55, 0.08, 0.04), -0.6, metal);
}

}  // namespace parts

namespace {

using namespace parts;

Scene makeOffice(std::uint64_t seed, const PhotoLibrary* photos) {
  using namespace textures;
  Scene s;
  s.name = "office";
  // With photographs: posters and window views from photos, their fine detail on walls, floor and desks.
  const bool real = photos && !photos->empty();
  auto poster = [&](int w, int h, std::uint64_t sd) {
    return real ? photos->poster(w, h, sd) : textures::poster(w, h, sd);
  };
  auto detail = [&](cv::Mat base, std::uint64_t sd, double amount) {
    return real ? photos->detail(base, sd + 1000, amount) : base;
  };
  const double x0 = -2.5, x1 = 2.5, y0 = -3.0, y1 = 3.0, H = 3.0;
  auto floor = tex(detail(carpet(512, seed + 1, {0.42f, 0.40f, 0.38f}), seed + 1, 0.15), 1.2, 1.2);
  auto ceiling = tex(ceilingTiles(512, seed + 2), 1.2, 1.2);
  std::vector<TexturePtr> walls{
      tex(detail(paint(256, seed + 3, {0.80f, 0.84f, 0.86f}, 0.10), seed + 3, 0.05), 2.0, 2.0),
      tex(detail(paint(256, seed + 4, {0.70f, 0.80f, 0.84f}, 0.10), seed + 4, 0.05), 2.0, 2.0),
      tex(detail(paint(256, seed + 5, {0.78f, 0.82f, 0.80f}, 0.10), seed + 5, 0.05), 2.0, 2.0),
      tex(detail(paint(256, seed + 6, {0.72f, 0.78f, 0.86f}, 0.10), seed + 6, 0.05), 2.0, 2.0)};
  addRoom(s, floor, ceiling, walls, x0, x1, y0, y1, H);
  const auto W = roomWalls(x0, x1, y0, y1, H);

  auto woodTop =
      tex(detail(wood(512, seed + 7, {0.20f, 0.33f, 0.50f}, {0.42f, 0.60f, 0.78f}), seed + 7, 0.1), 0.8, 0.8);
  auto metal = tex(fractalNoise(128, seed + 8, {0.25f, 0.25f, 0.27f}, {0.40f, 0.40f, 0.42f}, 8, 3, 0.5), 0.3, 0.3);
  auto darkWood = tex(wood(256, seed + 9, {0.10f, 0.16f, 0.25f}, {0.22f, 0.32f, 0.45f}), 0.6, 0.6);
  auto frame = tex(fractalNoise(128, seed + 10, {0.85f, 0.85f, 0.85f}, {0.95f, 0.95f, 0.95f}, 4, 2, 0.5), 0.5, 0.5);
  auto skirting = tex(fractalNoise(64, seed + 11, {0.18f, 0.18f, 0.18f}, {0.26f, 0.26f, 0.26f}, 4, 2, 0.5), 0.5, 0.5);

  // Far wall: posters, a whiteboard, a window with mullions, shelves full of books.
  const Wall& far = W[0];
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.55, 1.25, 0.70, 0.95,
           tex(poster(420, 570, seed + 12), 0.7, 0.95, false));
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 1.55, 1.10, 1.40, 0.90,
           tex(textPage(700, 450, seed + 13, {0.96f, 0.96f, 0.96f}, {0.5f, 0.2f, 0.1f}, 0.9), 1.4, 0.9, false));
  addFrame(s.quads, far, 1.55, 1.10, 1.40, 0.90, 0.03, 0.03, metal, true);
  // Windows: glass gives the Kinect no depth (ir_return 0); with photos, a bright view outside.
  auto window = [&](int w, int h, std::uint64_t sd, cv::Vec3f dark, cv::Vec3f light, double mu, double mv) {
    return tex(real ? photos->view(w, h, sd) : fractalNoise(256, sd, dark, light, 2, 3, 0.5), mu, mv, false);
  };
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 3.25, 1.05, 1.20, 1.25,
           window(384, 400, seed + 14, {0.85f, 0.70f, 0.55f}, {0.98f, 0.90f, 0.80f}, 1.2, 1.25));
  s.quads.back().ir_return = 0.0f;
  if (real) s.quads.back().emission = 1.1f;
  addFrame(s.quads, far, 3.25, 1.05, 1.20, 1.25, 0.06, 0.08, frame, true);
  addBox(s.quads, far.corner + 3.85 * far.right + 1.675 * far.up + 0.04 * far.inward, V3(0.04, 0.06, 1.25), 0, frame);
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.1, 0.35, 1.2, 0.45,
           tex(bookSpines(600, 225, seed + 15), 1.2, 0.45, false), 0.25);
  addBox(s.quads, far.corner + 0.7 * far.right + 0.34 * far.up + 0.15 * far.inward, V3(1.25, 0.3, 0.02), 0, darkWood);
  addBox(s.quads, far.corner + 0.7 * far.right + 0.82 * far.up + 0.15 * far.inward, V3(1.25, 0.3, 0.02), 0, darkWood);

  // Left wall: door with frame, a poster, a tall cabinet. Right wall: a second window, a poster, a cabinet.
  const Wall& left = W[2];
  wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 3.9, 0.0, 0.9, 2.05, darkWood);
  addFrame(s.quads, left, 3.9, 0.0, 0.9, 2.05, 0.07, 0.05, frame, false);
  wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 2.2, 1.2, 0.8, 1.1,
           tex(poster(400, 550, seed + 16), 0.8, 1.1, false));
  const Wall& right = W[3];
  wallQuad(s.quads, right.corner, right.right, right.up, right.inward, 1.4, 1.0, 0.75, 1.0,
           tex(poster(380, 500, seed + 17), 0.75, 1.0, false));
  wallQuad(s.quads, right.corner, right.right, right.up, right.inward, 3.0, 1.0, 1.4, 1.3,
           window(448, 416, seed + 18, {0.80f, 0.68f, 0.55f}, {0.98f, 0.92f, 0.82f}, 1.4, 1.3));
  s.quads.back().ir_return = 0.0f;
  if (real) s.quads.back().emission = 1.1f;
  addFrame(s.quads, right, 3.0, 1.0, 1.4, 1.3, 0.06, 0.08, frame, true);
  const Wall& back = W[1];
  wallQuad(s.quads, back.corner, back.right, back.up, back.inward, 1.8, 1.1, 0.9, 1.2,
           tex(poster(450, 600, seed + 19), 0.9, 1.2, false));
  addSkirting(s.quads, W, skirting);

  // Cabinets: laminate with drawer fronts.
  cv::Mat drawers = fractalNoise(256, seed + 20, {0.55f, 0.62f, 0.66f}, {0.70f, 0.76f, 0.80f}, 4, 3, 0.5);
  for (int k = 1; k < 4; ++k) cv::line(drawers, {0, k * 64}, {256, k * 64}, cv::Scalar(60, 60, 60), 2);
  for (int k = 0; k < 4; ++k)
    cv::rectangle(drawers, {108, k * 64 + 26}, {148, k * 64 + 34}, cv::Scalar(40, 40, 40), -1);
  auto drawerTex = tex(drawers, 0.5, 0.8, false);
  auto laminate = tex(fractalNoise(128, seed + 21, {0.55f, 0.62f, 0.66f}, {0.70f, 0.76f, 0.80f}, 4, 3, 0.5), 0.5, 0.5);
  addBox(s.quads, V3(2.05, 2.6, 0.4), V3(0.5, 0.5, 0.8), 0,
         {laminate, laminate, laminate, drawerTex, laminate, laminate});
  addBox(s.quads, V3(-2.2, 0.9, 0.9), V3(0.5, 0.6, 1.8), -M_PI / 2,
         {laminate, laminate, laminate, tex(drawers, 0.6, 1.8, false), laminate, laminate});

  // Two desks with monitors, keyboards, books, papers and boxes.
  addDesk(s, V3(-0.75, 2.0, 0), 1.35, 0.8, woodTop, metal);
  addDesk(s, V3(0.75, 2.0, 0), 1.35, 0.8, woodTop, metal);
  for (int k = 0; k < 2; ++k) {
    const double cx = k == 0 ? -0.75 : 0.75;
    auto scr = tex(screen(480, 300, seed + 30 + k), 0.55, 0.34, false);
    addBox(s.quads, V3(cx, 2.15, 0.76 + 0.1), V3(0.06, 0.06, 0.2), 0, metal);
    addBox(s.quads, V3(cx, 2.15, 0.76 + 0.38), V3(0.58, 0.04, 0.37), 0, {metal, metal, metal, nullptr, metal, metal});
    s.quads.push_back({V3(cx - 0.275, 2.128, 0.76 + 0.21), V3(0.55, 0, 0), V3(0, 0, 0.34), scr});
    s.quads.back().ir_return = 0.35f;  // a glossy screen returns little of the pattern
    addBox(s.quads, V3(cx, 1.85, 0.765), V3(0.45, 0.15, 0.02), 0,
           {metal, metal, metal, metal, tex(keyboard(450, 150), 0.45, 0.15, false), metal});
    // papers lying on the desk
    s.quads.push_back(
        {V3(cx + 0.3, 1.7, 0.7615), V3(0.21, 0, 0), V3(0, 0.297, 0),
         tex(textPage(210, 297, seed + 40 + k, {0.95f, 0.95f, 0.95f}, {0.1f, 0.1f, 0.1f}, 0.3), 0.21, 0.297, false)});
    // a pile of books and a box
    addBox(s.quads, V3(cx - 0.45, 2.05, 0.80), V3(0.25, 0.32, 0.08), 0.2,
           {tex(bookSpines(200, 64, seed + 50 + k), 0.25, 0.08, false), darkWood, darkWood,
            tex(bookSpines(200, 64, seed + 52 + k), 0.25, 0.08, false),
            tex(poster(250, 320, seed + 54 + k), 0.25, 0.32, false), darkWood});
  }
  auto card = tex(cardboard(256, seed + 60), 0.45, 0.45);
  addBox(s.quads, V3(1.7, 1.8, 0.2), V3(0.4, 0.4, 0.4), 0.3, card);
  addBox(s.quads, V3(1.65, 1.82, 0.55), V3(0.3, 0.3, 0.3), 0.1, card);
  addBox(s.quads, V3(-1.8, 2.2, 0.15), V3(0.35, 0.5, 0.3), -0.2, card);

  auto cloth = tex(fabric(256, seed + 61, {0.35f, 0.22f, 0.18f}), 0.3, 0.3);
  s.seats = {V3(-0.7, 1.35, 0.47), V3(0.8, 1.35, 0.47)};
  for (const auto& seat : s.seats) addChair(s, seat + V3(0, 0.05, 0), cloth, metal);

  s.lights = {{V3(-1.2, 0.5, 2.9), 0.55}, {V3(1.2, 1.5, 2.9), 0.55}, {V3(0.0, -1.5, 2.9), 0.35}};
  s.ambient = 0.42;
  s.camera_position = V3(0.0, -0.3, 1.35);
  s.look_at = V3(0.0, 2.2, 0.9);
  s.walk_area = {-1.9, 1.9, 0.9, 1.4};
  return s;
}

Scene makeLowTexture(std::uint64_t seed) {
  using namespace textures;
  Scene s;
  s.name = "lowtex";
  const double x0 = -2.5, x1 = 2.5, y0 = -3.0, y1 = 3.0, H = 3.0;
  auto floor = tex(paint(256, seed + 1, {0.50f, 0.52f, 0.54f}, 0.06), 2.0, 2.0);
  auto ceiling = tex(paint(128, seed + 2, {0.92f, 0.92f, 0.92f}, 0.02), 2.0, 2.0);
  std::vector<TexturePtr> walls{tex(paint(128, seed + 3, {0.86f, 0.87f, 0.88f}, 0.02), 2.5, 2.5),
                                tex(paint(128, seed + 4, {0.84f, 0.86f, 0.88f}, 0.02), 2.5, 2.5)};
  addRoom(s, floor, ceiling, walls, x0, x1, y0, y1, H);
  const auto W = roomWalls(x0, x1, y0, y1, H);
  auto frame = tex(paint(64, seed + 5, {0.25f, 0.22f, 0.20f}, 0.02), 0.5, 0.5);
  auto doorTex = tex(paint(64, seed + 6, {0.55f, 0.60f, 0.66f}, 0.02), 1.0, 1.0);
  auto sky = tex(paint(64, seed + 7, {0.95f, 0.88f, 0.80f}, 0.03), 1.0, 1.0);
  auto shelf = tex(paint(64, seed + 8, {0.35f, 0.45f, 0.55f}, 0.02), 0.5, 0.5);
  auto skirting = tex(paint(64, seed + 9, {0.20f, 0.20f, 0.20f}, 0.02), 0.5, 0.5);

  const Wall& far = W[0];
  // two doors and a window with mullions on the far wall
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 0.5, 0.0, 0.9, 2.05, doorTex);
  addFrame(s.quads, far, 0.5, 0.0, 0.9, 2.05, 0.08, 0.05, frame, false);
  addBox(s.quads, far.corner + 1.25 * far.right + 1.0 * far.up + 0.03 * far.inward, V3(0.04, 0.05, 0.12), 0, frame);
  wallQuad(s.quads, far.corner, far.right, far.up, far.inward, 2.0, 1.0, 1.4, 1.2, sky);
  addFrame(s.quads, far, 2.0, 1.0, 1.4, 1.2, 0.07, 0.08, frame, true);
  addBox(s.quads, far.corner + 2.7 * far.right + 1.6 * far.up + 0.04 * far.inward, V3(0.04, 0.05, 1.2), 0, frame);
  addBox(s.quads, far.corner + 2.7 * far.right + 1.6 * far.up + 0.04 * far.inward, V3(1.4, 0.05, 0.04), 0, frame);
  // empty shelves: long horizontal edges
  for (double h : {0.5, 0.9, 1.3, 1.7})
    addBox(s.quads, far.corner + 4.2 * far.right + h * far.up + 0.15 * far.inward, V3(1.2, 0.3, 0.025), 0, shelf);
  for (double u : {3.6, 4.8})
    addBox(s.quads, far.corner + u * far.right + 1.1 * far.up + 0.15 * far.inward, V3(0.025, 0.3, 1.25), 0, shelf);
  const Wall& left = W[2];
  wallQuad(s.quads, left.corner, left.right, left.up, left.inward, 3.5, 0.0, 0.9, 2.05, doorTex);
  addFrame(s.quads, left, 3.5, 0.0, 0.9, 2.05, 0.08, 0.05, frame, false);
  const Wall& right = W[3];
  wallQuad(s.quads, right.corner, right.right, right.up, right.inward, 2.5, 1.0, 1.6, 1.2, sky);
  addFrame(s.quads, right, 2.5, 1.0, 1.6, 1.2, 0.07, 0.08, frame, true);
  addSkirting(s.quads, W, skirting);
  // a plain cabinet and a radiator with fins (parallel strong lines)
  addBox(s.quads, V3(-1.6, 2.6, 0.45), V3(0.8, 0.5, 0.9), 0, shelf);
  for (int k = 0; k < 12; ++k)
    addBox(s.quads, far.corner + (2.1 + 0.1 * k) * far.right + 0.5 * far.up + 0.06 * far.inward, V3(0.05, 0.06, 0.5), 0,
           frame);

  s.seats = {V3(-0.7, 1.35, 0.47), V3(0.8, 1.35, 0.47)};
  s.lights = {{V3(-1.0, 0.5, 2.9), 0.6}, {V3(1.0, 1.5, 2.9), 0.6}};
  s.ambient = 0.45;
  s.camera_position = V3(0.0, -0.3, 1.35);
  s.look_at = V3(0.0, 2.5, 1.1);
  s.walk_area = {-1.9, 1.9, 0.9, 1.4};
  return s;
}

}  // namespace

void addBox(std::vector<Quad>& quads, const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw,
            const std::vector<TexturePtr>& faces, int actor) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const V3 ex = R.col(0) * size.x(), ey = R.col(1) * size.y(), ez = R.col(2) * size.z();
  const V3 lo = c - 0.5 * (ex + ey + ez);
  auto face = [&](std::size_t k, const V3& o, const V3& u, const V3& v) {
    if (k < faces.size() && faces[k]) quads.push_back({o, u, v, faces[k], actor});
  };
  // Edges chosen so that u runs left-to-right and v upwards for a viewer outside the face.
  face(0, lo + ex, ey, ez);        // +x
  face(1, lo + ey, -ey, ez);       // -x
  face(2, lo + ey + ex, -ex, ez);  // +y
  face(3, lo, ex, ez);             // -y
  face(4, lo + ez, ex, ey);        // top
  face(5, lo + ey, ex, -ey);       // bottom
}

void addBox(std::vector<Quad>& quads, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw,
            const TexturePtr& texture, int actor) {
  addBox(quads, centre, size, yaw, std::vector<TexturePtr>(6, texture), actor);
}

Scene makeScene(const std::string& name, std::uint64_t seed) { return makeScene(name, seed, nullptr); }

Scene makeScene(const std::string& name, std::uint64_t seed, const PhotoLibrary* photos) {
  if (name == "office") return makeOffice(seed, photos);
  if (name == "lowtex") return makeLowTexture(seed);
  if (name == "lab") return makeLab(seed, photos);
  if (name == "corridor") return makeCorridor(seed, photos);
  if (name == "desk") return makeDesk(seed, photos);
  throw std::invalid_argument("unknown scene '" + name + "' (expected office, lowtex, lab, corridor or desk)");
}

std::vector<std::string> sceneNames() { return {"office", "lowtex", "lab", "corridor", "desk"}; }

}  // namespace ilslam::sim
