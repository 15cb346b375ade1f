#pragma once
// The static world of a synthetic sequence: textured rectangles (walls, furniture faces, posters), point lights,
// and where the camera and the people go. World frame: metres, z up, floor at z = 0.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/texture.hpp"

namespace ilslam::sim {

// A textured rectangle: corner `origin`, perpendicular edges `edge_u` and `edge_v`. Seen from the front, origin is
// the bottom-left corner, edge_u runs right and edge_v up: the texture image appears upright. The texture is
// addressed in metres along the edges (tiled textures repeat, others stretch once over the rectangle).
struct Quad {
  Eigen::Vector3d origin, edge_u, edge_v;
  TexturePtr texture;
  int actor = 0;  // 0: static scene; k > 0: the k-th person
  // Share of the Kinect's IR pattern that comes back (1: matte; lower: dark, shiny or glass surfaces, which give
  // holes in the depth image when DepthSensorOptions::ir_dropout is on).
  float ir_return = 1.0f;
  // > 0: the surface emits this much light and ignores the room's lights (the view through a window).
  float emission = 0.0f;
};

struct Light {
  Eigen::Vector3d position;
  double intensity = 1.0;  // at 2 m; falls off with distance
};

// Where the people may walk (a rectangle on the floor) and sit.
struct StageArea {
  double x_min, x_max, y_min, y_max;
};

struct Scene {
  std::string name;
  std::vector<Quad> quads;
  std::vector<Light> lights;
  double ambient = 0.4;
  Eigen::Vector3d camera_position;            // start of every camera motion preset
  Eigen::Vector3d look_at;                    // what the camera looks at
  StageArea walk_area;                        // between the camera and the scene, where walkers cross the view
  std::vector<Eigen::Vector3d> seats;         // seat positions (x, y, seat height) facing -y (towards the camera side)
  Eigen::Vector3d turn_position{0, 0, 1.35};  // where the `turn` camera motion stands (facing each wall in turn)
};

class PhotoLibrary;

// Adds an axis-aligned box (rotated by yaw about z around its centre) as 6 quads; textures per face in the order
// +x, -x, +y, -y, +z (top), -z (bottom); a null texture skips the face.
void addBox(std::vector<Quad>& quads, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw,
            const std::vector<TexturePtr>& faces, int actor = 0);
// Same texture on all faces.
void addBox(std::vector<Quad>& quads, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw,
            const TexturePtr& texture, int actor = 0);

// "office": textured, TUM fr3-like desk area seen from about 2 m. "lowtex": plain walls with door and window frames,
// shelves and skirting: strong straight edges, few corners. Throws std::invalid_argument for another name.
Scene makeScene(const std::string& name, std::uint64_t seed);
// With photographs (posters, wall and floor detail, the view through windows; null: procedural textures only), and
// the scenes that need them: "lab" (a 7 x 12 m open office, far wall beyond the depth range, windows with a
// distant view), "corridor" (2.6 x 18 m, its far end beyond range) and "desk" (two desks in a 5.4 x 5.6 m room, in
// the frame of the fr2/desk ground truth, for its real path). Throws std::invalid_argument.
Scene makeScene(const std::string& name, std::uint64_t seed, const PhotoLibrary* photos);
std::vector<std::string> sceneNames();

}  // namespace ilslam::sim
