#include "sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ilslam::sim {

namespace {

struct CameraQuad {
  Eigen::Vector3d o, u, v, n;  // in the camera frame; n = unit normal
  double inv_uu, inv_vv, len_u, len_v;
  int x0, x1, y0, y1;  // pixel bounding box (inclusive)
};

bool prepare(const Quad& q, const Eigen::Isometry3d& T_cw, const PinholeCamera& cam, double near, CameraQuad& c) {
  c.o = T_cw * q.origin;
  c.u = T_cw.linear() * q.edge_u;
  c.v = T_cw.linear() * q.edge_v;
  c.n = c.u.cross(c.v);
  const double nn = c.n.norm();
  if (nn < 1e-12) return false;
  c.n /= nn;
  c.inv_uu = 1.0 / c.u.squaredNorm();
  c.inv_vv = 1.0 / c.v.squaredNorm();
  c.len_u = std::sqrt(c.u.squaredNorm());
  c.len_v = std::sqrt(c.v.squaredNorm());
  // Clip the rectangle against the near plane (Sutherland-Hodgman), then bound the projection of what is left:
  // walls and floor that pass beside the camera then only cover the pixels they can reach.
  const Eigen::Vector3d corners[4] = {c.o, c.o + c.u, c.o + c.u + c.v, c.o + c.v};
  std::vector<Eigen::Vector3d> poly;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d& a = corners[k];
    const Eigen::Vector3d& b = corners[(k + 1) % 4];
    const bool a_in = a.z() >= near, b_in = b.z() >= near;
    if (a_in) poly.push_back(a);
    if (a_in != b_in) poly.push_back(a + (b - a) * ((near - a.z()) / (b.z() - a.z())));
  }
  if (poly.empty()) return false;
  double xmin = 1e18, xmax = -1e18, ymin = 1e18, ymax = -1e18;
  for (const auto& p : poly) {
    const double z = std::max(p.z(), near);
    const double x = cam.fx * p.x() / z + cam.cx, y = cam.fy * p.y() / z + cam.cy;
    xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  }
  auto clampTo = [](double v, int hi) { return static_cast<int>(std::clamp(v, -1.0, static_cast<double>(hi + 1))); };
  c.x0 = std::max(0, clampTo(std::floor(xmin), cam.width)),
  c.x1 = std::min(cam.width - 1, clampTo(std::ceil(xmax), cam.width));
  c.y0 = std::max(0, clampTo(std::floor(ymin), cam.height)),
  c.y1 = std::min(cam.height - 1, clampTo(std::ceil(ymax), cam.height));
  return c.x0 <= c.x1 && c.y0 <= c.y1;
}

}  // namespace

RenderOutput render(const std::vector<Quad>& quads, const std::vector<Light>& lights, double ambient,
                    const Eigen::Isometry3d& T_wc, const PinholeCamera& cam, const RenderOptions& options) {
  const int W = cam.width, H = cam.height;
  const Eigen::Isometry3d T_cw = T_wc.inverse();
  cv::Mat zbuf(H, W, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  cv::Mat id(H, W, CV_32S, cv::Scalar(-1));
  cv::Mat st(H, W, CV_32FC2, cv::Scalar(0, 0));

  std::vector<CameraQuad> cq(quads.size());
  for (std::size_t k = 0; k < quads.size(); ++k) {
    CameraQuad& c = cq[k];
    if (!prepare(quads[k], T_cw, cam, options.near_plane, c)) continue;
    const Texture* alpha = quads[k].texture && quads[k].texture->hasAlpha() ? quads[k].texture.get() : nullptr;
    const double nO = c.n.dot(c.o), oU = c.o.dot(c.u), oV = c.o.dot(c.v);
    for (int y = c.y0; y <= c.y1; ++y) {
      const double dy = (y - cam.cy) / cam.fy;  // pixel (x, y) is centred at image coordinates (x, y)
      float* zrow = zbuf.ptr<float>(y);
      int* idrow = id.ptr<int>(y);
      cv::Vec2f* strow = st.ptr<cv::Vec2f>(y);
      for (int x = c.x0; x <= c.x1; ++x) {
        const double dx = (x - cam.cx) / cam.fx;
        const double denom = c.n.x() * dx + c.n.y() * dy + c.n.z();
        if (std::abs(denom) < 1e-12) continue;
        const double z = nO / denom;
        if (z <= options.near_plane || z >= zrow[x]) continue;
        const double du = c.u.x() * dx + c.u.y() * dy + c.u.z(), dv = c.v.x() * dx + c.v.y() * dy + c.v.z();
        const double s = (z * du - oU) * c.inv_uu, t = (z * dv - oV) * c.inv_vv;
        if (s < 0 || s >= 1 || t < 0 || t >= 1) continue;
        if (alpha && !alpha->opaque(s, 1.0 - t)) continue;
        zrow[x] = static_cast<float>(z);
        idrow[x] = static_cast<int>(k);
        strow[x] = cv::Vec2f(static_cast<float>(s), static_cast<float>(t));
      }
    }
  }

  RenderOutput out;
  out.depth = cv::Mat(H, W, CV_32F, cv::Scalar(0));
  out.actor = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  out.ir = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  if (options.shade) out.colour = cv::Mat(H, W, CV_32FC3, cv::Scalar(0, 0, 0));
  const double f = std::sqrt(cam.fx * cam.fy);
  for (int y = 0; y < H; ++y) {
    const int* idrow = id.ptr<int>(y);
    const float* zrow = zbuf.ptr<float>(y);
    const cv::Vec2f* strow = st.ptr<cv::Vec2f>(y);
    for (int x = 0; x < W; ++x) {
      const int k = idrow[x];
      if (k < 0) continue;
      const double z = zrow[x];
      out.depth.at<float>(y, x) = static_cast<float>(z);
      out.actor.at<uint8_t>(y, x) = static_cast<uint8_t>(std::min(255, quads[k].actor));
      out.ir.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255.0f * quads[k].ir_return);
      if (!options.shade || !quads[k].texture) continue;
      const CameraQuad& c = cq[k];
      const Eigen::Vector3d d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d pc = z * d;
      Eigen::Vector3d n = c.n;
      if (n.dot(pc) > 0) n = -n;  // the side facing the camera
      const double cos_incidence = std::max(0.05, std::abs(n.dot(d.normalized())));
      // Pixel footprint on the surface: z/f across, z/(f cos) along the slant; the geometric mean keeps detail
      // while avoiding aliasing at grazing angles.
      const double footprint = z / f / std::sqrt(cos_incidence);
      const cv::Vec2f s = strow[x];
      // Texture rows run downwards while edge_v points up: row 0 is at the far end of edge_v.
      const cv::Vec3f albedo = quads[k].texture->sample(s[0] * c.len_u, (1.0f - s[1]) * c.len_v, footprint);
      const Eigen::Vector3d pw = T_wc * pc, nw = T_wc.linear() * n;
      double light = ambient;
      if (quads[k].emission > 0) {
        out.colour.at<cv::Vec3f>(y, x) = albedo * quads[k].emission;
        continue;
      }
      for (const Light& l : lights) {
        const Eigen::Vector3d to = l.position - pw;
        const double dist2 = to.squaredNorm();
        const double lambert = std::max(0.0, nw.dot(to) / std::sqrt(dist2));
        light += l.intensity * lambert * 4.0 / (dist2 + 1.0);
      }
      out.colour.at<cv::Vec3f>(y, x) = albedo * static_cast<float>(std::min(light, 1.4));
    }
  }
  return out;
}

}  // namespace ilslam::sim
