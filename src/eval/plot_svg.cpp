#include "eval/plot_svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "io/errors.hpp"

namespace ilslam {
namespace {

std::string escapeXml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// A rectangular plot area mapping data coordinates to SVG pixels, with axes, ticks and labels.
class Panel {
 public:
  Panel(std::ostringstream& out, double x, double y, double w, double h) : out_(out), px_(x), py_(y), pw_(w), ph_(h) {}

  void setRange(double x0, double x1, double y0, double y1, bool equal_aspect) {
    auto pad = [](double& lo, double& hi) {
      if (!(hi > lo)) {
        lo -= 0.5;
        hi += 0.5;
      }
      const double m = 0.05 * (hi - lo);
      lo -= m;
      hi += m;
    };
    pad(x0, x1);
    pad(y0, y1);
    if (equal_aspect) {  // same metres per pixel on both axes, so a top view is not distorted
      const double sx = (x1 - x0) / pw_, sy = (y1 - y0) / ph_, s = std::max(sx, sy);
      const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
      x0 = cx - 0.5 * s * pw_;
      x1 = cx + 0.5 * s * pw_;
      y0 = cy - 0.5 * s * ph_;
      y1 = cy + 0.5 * s * ph_;
    }
    x0_ = x0, x1_ = x1, y0_ = y0, y1_ = y1;
  }
  double X(double x) const { return px_ + (x - x0_) / (x1_ - x0_) * pw_; }
  double Y(double y) const { return py_ + ph_ - (y - y0_) / (y1_ - y0_) * ph_; }

  void axes(const std::string& xlabel, const std::string& ylabel, const std::string& title) {
    out_ << fmt::format("<rect x='{:.1f}' y='{:.1f}' width='{:.1f}' height='{:.1f}' fill='none' stroke='#444'/>\n", px_,
                        py_, pw_, ph_);
    for (double t : ticks(x0_, x1_)) {
      out_ << fmt::format(
          "<line x1='{0:.1f}' y1='{1:.1f}' x2='{0:.1f}' y2='{2:.1f}' stroke='#ddd'/>"
          "<text x='{0:.1f}' y='{3:.1f}' font-size='11' text-anchor='middle'>{4:g}</text>\n",
          X(t), py_, py_ + ph_, py_ + ph_ + 14, t);
    }
    for (double t : ticks(y0_, y1_)) {
      out_ << fmt::format(
          "<line x1='{0:.1f}' y1='{1:.1f}' x2='{2:.1f}' y2='{1:.1f}' stroke='#ddd'/>"
          "<text x='{3:.1f}' y='{4:.1f}' font-size='11' text-anchor='end'>{5:g}</text>\n",
          px_, Y(t), px_ + pw_, px_ - 4, Y(t) + 4, t);
    }
    out_ << fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='12' text-anchor='middle'>{}</text>\n", px_ + pw_ / 2,
                        py_ + ph_ + 32, xlabel);
    out_ << fmt::format(
        "<text transform='translate({:.1f},{:.1f}) rotate(-90)' font-size='12' "
        "text-anchor='middle'>{}</text>\n",
        px_ - 44, py_ + ph_ / 2, ylabel);
    out_ << fmt::format("<text x='{:.1f}' y='{:.1f}' font-size='13' font-weight='bold'>{}</text>\n", px_, py_ - 8,
                        escapeXml(title));
  }

  void polyline(const std::vector<double>& xs, const std::vector<double>& ys, const std::string& colour, double width) {
    out_ << "<polyline fill='none' stroke='" << colour << "' stroke-width='" << width << "' points='";
    for (std::size_t k = 0; k < xs.size(); ++k) out_ << fmt::format("{:.1f},{:.1f} ", X(xs[k]), Y(ys[k]));
    out_ << "'/>\n";
  }

  void segment(double xa, double ya, double xb, double yb, const std::string& colour, double width) {
    out_ << fmt::format("<line x1='{:.1f}' y1='{:.1f}' x2='{:.1f}' y2='{:.1f}' stroke='{}' stroke-width='{}'/>\n",
                        X(xa), Y(ya), X(xb), Y(yb), colour, width);
  }

  void legend(const std::vector<std::pair<std::string, std::string>>& entries) {
    double y = py_ + 14;
    for (const auto& [label, colour] : entries) {
      out_ << fmt::format(
          "<line x1='{0:.1f}' y1='{1:.1f}' x2='{2:.1f}' y2='{1:.1f}' stroke='{3}' stroke-width='2'/>"
          "<text x='{4:.1f}' y='{5:.1f}' font-size='11'>{6}</text>\n",
          px_ + pw_ - 130, y, px_ + pw_ - 110, colour, px_ + pw_ - 104, y + 4, label);
      y += 16;
    }
  }

 private:
  static std::vector<double> ticks(double lo, double hi) {
    const double raw = (hi - lo) / 6.0;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * mag >= raw) {
        step = m * mag;
        break;
      }
    std::vector<double> t;
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-12; v += step) t.push_back(std::abs(v) < 1e-12 ? 0 : v);
    return t;
  }

  std::ostringstream& out_;
  double px_, py_, pw_, ph_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
};

std::pair<double, double> rangeOf(const std::vector<double>& v) {
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

void save(const std::filesystem::path& file, const std::string& title, const std::ostringstream& body, double w,
          double h) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  if (!out) throw std::runtime_error(locate(file, 0, "cannot open for writing"));
  out << fmt::format(
             "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
             "font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n",
             w, h)
      << fmt::format("<text x='20' y='22' font-size='15' font-weight='bold'>{}</text>\n", escapeXml(title))
      << body.str() << "</svg>\n";
  if (!out) throw std::runtime_error(locate(file, 0, "write failed"));
}

std::vector<double> relativeTimes(const std::vector<double>& stamps) {
  std::vector<double> t;
  for (double s : stamps) t.push_back(s - stamps.front());
  return t;
}

}  // namespace

void writeAtePlotSvg(const std::filesystem::path& file, const AteResult& ate, const std::string& title) {
  if (ate.gt.empty()) throw std::invalid_argument("writeAtePlotSvg: empty result");
  std::ostringstream svg;
  std::vector<double> gx, gy, ex, ey;
  for (std::size_t k = 0; k < ate.gt.size(); ++k) {
    gx.push_back(ate.gt[k].x());
    gy.push_back(ate.gt[k].y());
    ex.push_back(ate.aligned[k].x());
    ey.push_back(ate.aligned[k].y());
  }
  std::vector<double> all_x = gx, all_y = gy;
  all_x.insert(all_x.end(), ex.begin(), ex.end());
  all_y.insert(all_y.end(), ey.begin(), ey.end());
  auto [x0, x1] = rangeOf(all_x);
  auto [y0, y1] = rangeOf(all_y);

  Panel top(svg, 70, 60, 460, 460);
  top.setRange(x0, x1, y0, y1, true);
  top.axes("x [m]", "y [m]", "top view");
  for (std::size_t k = 0; k < gx.size(); ++k) top.segment(gx[k], gy[k], ex[k], ey[k], "#e33", 0.6);
  top.polyline(gx, gy, "#000", 1.4);
  top.polyline(ex, ey, "#27c", 1.4);
  top.legend({{"ground truth", "#000"}, {"estimate (aligned)", "#27c"}, {"difference", "#e33"}});

  const auto t = relativeTimes(ate.stamps);
  Panel err(svg, 620, 60, 460, 460);
  auto [t0, t1] = rangeOf(t);
  err.setRange(t0, t1, 0.0, ate.stats.max, false);
  err.axes("time [s]", "translational error [m]", "ATE over time");
  err.polyline(t, ate.errors, "#e33", 1.2);
  err.segment(t0, ate.stats.rmse, t1, ate.stats.rmse, "#555", 0.8);
  err.legend({{"error", "#e33"}, {"rmse", "#555"}});
  save(file, title + fmt::format(" - ATE RMSE {:.4f} m ({} pairs)", ate.stats.rmse, ate.stats.count), svg, 1120, 580);
}

void writeRpePlotSvg(const std::filesystem::path& file, const RpeResult& rpe, const std::string& title) {
  if (rpe.pairs.empty()) throw std::invalid_argument("writeRpePlotSvg: empty result");
  std::ostringstream svg;
  std::vector<double> stamps, trans, rot;
  for (const auto& p : rpe.pairs) {
    stamps.push_back(p.est_stamp0);
    trans.push_back(p.translation);
    rot.push_back(p.rotation * 180.0 / M_PI);
  }
  const auto t = relativeTimes(stamps);
  auto [t0, t1] = rangeOf(t);
  Panel a(svg, 70, 60, 460, 400);
  a.setRange(t0, t1, 0.0, rpe.translation.max, false);
  a.axes("time [s]", "translational error [m]", fmt::format("translation, RMSE {:.4f} m", rpe.translation.rmse));
  a.polyline(t, trans, "#27c", 1.2);
  Panel b(svg, 620, 60, 460, 400);
  b.setRange(t0, t1, 0.0, rpe.rotation_deg.max, false);
  b.axes("time [s]", "rotational error [deg]", fmt::format("rotation, RMSE {:.4f} deg", rpe.rotation_deg.rmse));
  b.polyline(t, rot, "#c72", 1.2);
  save(file, title + fmt::format(" - RPE ({} pairs)", rpe.translation.count), svg, 1120, 520);
}

}  // namespace ilslam
