#include "dynamic/dynamic_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace ilslam {

float objectDepth(const cv::Mat& depth, const cv::Rect& box) {
  const cv::Rect centre = cv::Rect(box.x + box.width / 3, box.y + box.height * 15 / 100, std::max(1, box.width / 3),
                                   std::max(1, box.height * 45 / 100)) &
                          cv::Rect(0, 0, depth.cols, depth.rows);
  std::vector<float> d;
  d.reserve(static_cast<std::size_t>(centre.area()));
  for (int y = centre.y; y < centre.br().y; ++y) {
    const float* row = depth.ptr<float>(y);
    for (int x = centre.x; x < centre.br().x; ++x)
      if (row[x] > 0 && std::isfinite(row[x])) d.push_back(row[x]);
  }
  // Less than a quarter measured: the centre is not a surface to judge by.
  if (d.empty() || d.size() * 4 < static_cast<std::size_t>(centre.area())) return 0.0f;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

cv::Mat dynamicRegionMask(const std::vector<Detection>& dets, cv::Size size, const DynamicSettings& s,
                          const cv::Mat& depth) {
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  const bool by_depth = s.box_depth_margin_m > 0 && !depth.empty() && depth.size() == size && depth.type() == CV_32F;
  for (const auto& d : dets) {
    if (!isDynamic(d, s)) continue;
    if (s.use_masks && !d.mask.empty() && d.mask.size() == size) {
      mask |= d.mask;
      continue;
    }
    const cv::Rect2f b = grown(d.box, static_cast<float>(s.box_margin_px));
    const cv::Rect r =
        cv::Rect(cv::Point(static_cast<int>(std::floor(b.x)), static_cast<int>(std::floor(b.y))),
                 cv::Point(static_cast<int>(std::ceil(b.br().x)), static_cast<int>(std::ceil(b.br().y)))) &
        cv::Rect(0, 0, size.width, size.height);
    if (r.area() <= 0) continue;
    const float object = by_depth ? objectDepth(depth, r) : 0.0f;
    if (object <= 0) {
      mask(r).setTo(255);
      continue;
    }
    // The object and whatever is not clearly behind it (nearer, or unmeasured), grown by the edge margin: a corner
    // on the silhouette sees the object in its patch, and depth and colour are not perfectly registered.
    cv::Mat near = (depth(r) <= object + static_cast<float>(s.box_depth_margin_m)) | (depth(r) <= 0);
    if (s.box_depth_edge_px > 0)
      cv::dilate(near, near,
                 cv::getStructuringElement(cv::MORPH_RECT,
                                           cv::Size(2 * s.box_depth_edge_px + 1, 2 * s.box_depth_edge_px + 1)));
    cv::Mat roi = mask(r);
    roi |= near;
  }
  return mask;
}

const char* toString(EpipolarOutcome o) {
  switch (o) {
    case EpipolarOutcome::Checked: return "checked";
    case EpipolarOutcome::NoPreviousFrame: return "no_previous_frame";
    case EpipolarOutcome::TooFewMatches: return "too_few_matches";
    case EpipolarOutcome::NoMotion: return "no_motion";
    case EpipolarOutcome::Degenerate: return "homography";
    case EpipolarOutcome::Untrusted: return "untrusted_model";
  }
  return "?";
}

FlowTracks trackToPreviousFrame(const cv::Mat& prev_gray, const cv::Mat& gray, const std::vector<cv::KeyPoint>& kps) {
  std::vector<cv::Point2f> cur;
  for (const auto& kp : kps) cur.push_back(kp.pt);
  return trackToPreviousFrame(prev_gray, gray, cur);
}

FlowTracks trackToPreviousFrame(const cv::Mat& prev_gray, const cv::Mat& gray, const std::vector<cv::Point2f>& cur) {
  FlowTracks t;
  if (prev_gray.empty() || prev_gray.size() != gray.size() || cur.empty()) return t;
  std::vector<cv::Point2f> back;
  std::vector<uchar> st1, st2;
  std::vector<float> err;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01);
  cv::calcOpticalFlowPyrLK(gray, prev_gray, cur, t.prev, st1, err, cv::Size(15, 15), 2, crit);
  cv::calcOpticalFlowPyrLK(prev_gray, gray, t.prev, back, st2, err, cv::Size(15, 15), 2, crit);
  t.valid.assign(cur.size(), 0);
  for (std::size_t k = 0; k < cur.size(); ++k) {
    const cv::Point2f& p = t.prev[k];
    t.valid[k] = st1[k] && st2[k] && cv::norm(back[k] - cur[k]) <= 1.0 && p.x >= 0 && p.y >= 0 && p.x < gray.cols &&
                 p.y < gray.rows;
  }
  return t;
}

EpipolarResult epipolarCheck(const cv::Mat& prev_gray, const cv::Mat& prev_mask, const cv::Mat& gray,
                             const std::vector<cv::KeyPoint>& kps, std::vector<char>& keep, const DynamicSettings& s) {
  return epipolarCheck(trackToPreviousFrame(prev_gray, gray, kps), prev_mask, kps, keep, s);
}

EpipolarResult epipolarCheck(const FlowTracks& tracks, const cv::Mat& prev_mask, const std::vector<cv::KeyPoint>& kps,
                             std::vector<char>& keep, const DynamicSettings& s) {
  EpipolarResult r;
  if (tracks.empty()) return r;
  // The keypoints still kept, with their flow.
  std::vector<std::size_t> idx;
  std::vector<cv::Point2f> cur, prev;
  std::vector<char> valid;
  for (std::size_t i = 0; i < kps.size(); ++i)
    if (keep[i]) {
      idx.push_back(i);
      cur.push_back(kps[i].pt);
      prev.push_back(tracks.prev[i]);
      valid.push_back(tracks.valid[i]);
    }
  if (cur.empty()) {
    r.outcome = EpipolarOutcome::TooFewMatches;
    return r;
  }
  std::vector<cv::Point2f> model_prev, model_cur;
  std::vector<double> flow;
  std::vector<char> in_model(cur.size(), 0);
  for (std::size_t k = 0; k < cur.size(); ++k) {
    if (!valid[k]) continue;
    const bool was_dynamic = !prev_mask.empty() && inMask(prev_mask, prev[k]);
    if (was_dynamic) continue;
    in_model[k] = 1;
    model_prev.push_back(prev[k]);
    model_cur.push_back(cur[k]);
    flow.push_back(cv::norm(cur[k] - prev[k]));
  }
  r.matches = static_cast<int>(model_cur.size());
  if (r.matches < s.min_flow_matches) {
    r.outcome = EpipolarOutcome::TooFewMatches;
    return r;
  }
  std::vector<char> flagged(cur.size(), 0);
  std::nth_element(flow.begin(), flow.begin() + flow.size() / 2, flow.end());
  const double median_flow = flow[flow.size() / 2];
  if (median_flow < s.min_motion_px) {
    // The camera barely moved: no epipolar geometry to speak of, but then static points barely move either.
    r.outcome = EpipolarOutcome::NoMotion;
    for (std::size_t k = 0; k < cur.size(); ++k)
      flagged[k] = valid[k] && cv::norm(cur[k] - prev[k]) > s.still_flow_threshold_px;
  } else {
    std::vector<double> distance(cur.size(), 0.0);  // to the epipolar line, or from the homography's transfer
    double threshold = 0;
    std::vector<uchar> f_inliers, h_inliers;
    const cv::Mat F =
        cv::findFundamentalMat(model_prev, model_cur, cv::FM_RANSAC, s.epipolar_threshold_px, 0.99, f_inliers);
    const cv::Mat H = s.homography_ratio > 0 ? cv::findHomography(model_prev, model_cur, cv::RANSAC,
                                                                  2.0 * s.epipolar_threshold_px, h_inliers)
                                             : cv::Mat();
    const int nf = F.empty() ? 0 : cv::countNonZero(f_inliers), nh = H.empty() ? 0 : cv::countNonZero(h_inliers);
    if (F.rows != 3 || nf < s.min_flow_matches) {
      r.outcome = EpipolarOutcome::TooFewMatches;
      return r;
    }
    if (!H.empty() && nh >= s.homography_ratio * nf) {
      // Pure rotation, a planar scene, or too little parallax between consecutive frames: F is poorly determined
      // and the homography is the better model; points far from its transfer are dynamic.
      r.outcome = EpipolarOutcome::Degenerate;
      r.H = cv::Matx33d(H);
      const cv::Matx33d Hm(H);
      for (std::size_t k = 0; k < cur.size(); ++k) {
        if (!valid[k]) continue;
        const cv::Vec3d y = Hm * cv::Vec3d(prev[k].x, prev[k].y, 1.0);
        distance[k] = cv::norm(cv::Point2d(y[0] / y[2], y[1] / y[2]) - cv::Point2d(cur[k]));
      }
      threshold = 2.0 * s.epipolar_threshold_px;
    } else {
      r.outcome = EpipolarOutcome::Checked;
      const cv::Matx33d Fm(F);
      r.F = Fm;
      for (std::size_t k = 0; k < cur.size(); ++k) {
        if (!valid[k]) continue;
        const cv::Vec3d line = Fm * cv::Vec3d(prev[k].x, prev[k].y, 1.0);
        distance[k] = std::abs(line[0] * cur[k].x + line[1] * cur[k].y + line[2]) /
                      std::sqrt(line[0] * line[0] + line[1] * line[1]);
      }
      threshold = s.epipolar_threshold_px;
    }
    // Blur, noise and flow errors differ between cameras and scenes: the threshold is at least noise_factor
    // robust standard deviations (1.4826 x median) of the static model points' own distances.
    std::vector<double> model_distances;
    for (std::size_t k = 0; k < cur.size(); ++k)
      if (in_model[k]) model_distances.push_back(distance[k]);
    if (s.epipolar_noise_factor > 0 && !model_distances.empty()) {
      std::nth_element(model_distances.begin(), model_distances.begin() + model_distances.size() / 2,
                       model_distances.end());
      threshold = std::max(threshold, s.epipolar_noise_factor * 1.4826 * model_distances[model_distances.size() / 2]);
    }
    r.threshold_px = threshold;
    for (std::size_t k = 0; k < cur.size(); ++k) flagged[k] = valid[k] && distance[k] > threshold;
  }
  const int n_flagged = static_cast<int>(std::count(flagged.begin(), flagged.end(), 1));
  if (n_flagged > s.max_removed_share * cur.size()) {
    r.outcome = EpipolarOutcome::Untrusted;  // would wipe out the frame: the model is wrong, not the world
    return r;
  }
  for (std::size_t k = 0; k < cur.size(); ++k)
    if (flagged[k]) keep[idx[k]] = 0;
  r.removed = n_flagged;
  return r;
}

namespace {
// Nearest and farthest measured depth of p's 3 x 3 neighbourhood (0 when nothing is measured). A corner on a depth
// edge is usually the silhouette of the nearer surface and moves with it (the rule lines use too); but it may as
// well be a corner of the farther surface, seen beside the edge.
std::pair<float, float> depthRangeAt(const cv::Mat& depth, cv::Point2f p) {
  const int x = cvRound(p.x), y = cvRound(p.y);
  if (x < 1 || y < 1 || x >= depth.cols - 1 || y >= depth.rows - 1) return {0.0f, 0.0f};
  float near = std::numeric_limits<float>::max(), far = 0.0f;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const float z = depth.at<float>(y + dy, x + dx);
      if (z > 0.0f && std::isfinite(z)) near = std::min(near, z), far = std::max(far, z);
    }
  return far > 0.0f ? std::pair{near, far} : std::pair{0.0f, 0.0f};
}
}  // namespace

std::vector<char> liftPrevious(const cv::Mat& prev_depth, const std::vector<cv::Point2f>& prev, const cv::Mat& K,
                               const cv::Mat& dist, std::vector<cv::Point3f>& X, std::vector<cv::Point3f>* X_far) {
  std::vector<cv::Point2f> und = prev;  // undistorted pixels, all at once
  if (!dist.empty() && !prev.empty()) cv::undistortPoints(prev, und, K, dist, cv::noArray(), K);
  const cv::Matx33d Km(K);
  std::vector<char> lifted(prev.size(), 0);
  X.assign(prev.size(), cv::Point3f());
  if (X_far) X_far->assign(prev.size(), cv::Point3f());
  auto at = [&](std::size_t k, float z) {
    return cv::Point3f(static_cast<float>((und[k].x - Km(0, 2)) * z / Km(0, 0)),
                       static_cast<float>((und[k].y - Km(1, 2)) * z / Km(1, 1)), z);
  };
  for (std::size_t k = 0; k < prev.size(); ++k) {
    const auto [near, far] = depthRangeAt(prev_depth, prev[k]);
    if (near <= 0.0f) continue;
    X[k] = at(k, near);
    lifted[k] = 1;
    if (X_far && far > kDepthEdgeRatio * near) {
      (*X_far)[k] = at(k, far);
      lifted[k] = 2;
    }
  }
  return lifted;
}

ReprojectionResult reprojectionCheck(const FlowTracks& tracks, const cv::Mat& prev_depth, const cv::Mat& prev_mask,
                                     const cv::Mat& K, const cv::Mat& dist, const std::vector<cv::KeyPoint>& kps,
                                     std::vector<char>& keep, const DynamicSettings& s,
                                     const std::optional<RigidMotion>& prior, const std::vector<char>& removed_before) {
  ReprojectionResult r;
  if (tracks.empty() || prev_depth.empty() || prev_depth.type() != CV_32FC1) return r;
  // Kept keypoints with flow and a depth in the previous frame: 3D there (X), 2D here (x); those outside the
  // previous frame's dynamic regions also estimate the motion (model_X, model_x).
  // Keypoints an earlier check removed are judged too (never used for the motion, never counted as removed
  // here): a person moving across the epipolar lines loses its corners there, and its region is found only when
  // those corners are grouped with the rest of it.
  auto earlier = [&](std::size_t i) { return !removed_before.empty() && removed_before[i]; };
  std::vector<std::size_t> tracked;
  std::vector<cv::Point2f> prev;
  for (std::size_t i = 0; i < kps.size(); ++i)
    if ((keep[i] || earlier(i)) && tracks.valid[i]) tracked.push_back(i), prev.push_back(tracks.prev[i]);
  std::vector<cv::Point3f> lifted_X, lifted_far;
  const std::vector<char> lifted =
      liftPrevious(prev_depth, prev, K, dist, lifted_X, s.depth_edge_both_sides ? &lifted_far : nullptr);
  std::vector<std::size_t> idx;
  // X_alt: a keypoint on a depth edge is judged at both depths there (a static corner beside the edge belongs to
  // the farther surface, a silhouette corner to the nearer one); elsewhere the same point twice.
  std::vector<cv::Point3f> X, X_alt, model_X;
  std::vector<cv::Point2f> x, model_x;
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    if (!lifted[k]) continue;
    const std::size_t i = tracked[k];
    idx.push_back(i);
    X.push_back(lifted_X[k]);
    X_alt.push_back(lifted[k] == 2 ? lifted_far[k] : lifted_X[k]);
    x.push_back(kps[i].pt);
    const bool was_dynamic = !prev_mask.empty() && inMask(prev_mask, prev[k]);
    // The motion is estimated from points of known depth only.
    if (!was_dynamic && keep[i] && lifted[k] == 1) model_X.push_back(lifted_X[k]), model_x.push_back(kps[i].pt);
  }
  r.matches = static_cast<int>(model_X.size());
  if (r.matches < std::max(s.min_flow_matches, 6)) return r;
  // Inliers of a motion among the model points, within `gate` pixels.
  auto inliersOf = [&](const cv::Mat& rv, const cv::Mat& tv, double gate, std::vector<cv::Point3f>& in_X,
                       std::vector<cv::Point2f>& in_x) {
    std::vector<cv::Point2f> pr;
    cv::projectPoints(model_X, rv, tv, K, dist, pr);
    in_X.clear();
    in_x.clear();
    for (std::size_t k = 0; k < pr.size(); ++k)
      if (cv::norm(pr[k] - model_x[k]) <= gate) in_X.push_back(model_X[k]), in_x.push_back(model_x[k]);
    return static_cast<int>(in_X.size());
  };
  cv::Mat rvec, tvec;
  std::vector<cv::Point3f> in_X;
  std::vector<cv::Point2f> in_x;
  bool from_prior = false;  // the motion grew from the prior
  if (prior && s.prior_gate_px > 0) {
    // Start from the motion the camera has been making: a person the detector missed may cover more of the
    // image than the static scene, and the largest consensus would then be the person's motion.
    rvec = cv::Mat(prior->rvec, true);
    tvec = cv::Mat(prior->tvec, true);
    double gate = s.prior_gate_px;
    for (int round = 0; round < 3; ++round, gate = s.reprojection_threshold_px) {
      if (inliersOf(rvec, tvec, gate, in_X, in_x) < s.min_flow_matches) break;
      cv::solvePnPRefineLM(in_X, in_x, K, dist, rvec, tvec);
    }
    r.inliers = inliersOf(rvec, tvec, s.reprojection_threshold_px, in_X, in_x);
    from_prior = r.inliers >= std::max<double>(s.min_flow_matches, s.prior_min_share * model_X.size());
  }
  if (!from_prior) {
    cv::Mat inliers;
    // OpenCV's RANSAC draws from a fixed seed: the same frames give the same result.
    if (!cv::solvePnPRansac(model_X, model_x, K, dist, rvec, tvec, false, 200,
                            static_cast<float>(s.reprojection_threshold_px), 0.999, inliers, cv::SOLVEPNP_EPNP))
      return r;
    r.inliers = inliers.rows;
    if (r.inliers < s.min_flow_matches) return r;
    in_X.clear();
    in_x.clear();
    for (int k = 0; k < inliers.rows; ++k) {
      const int j = inliers.at<int>(k);
      in_X.push_back(model_X[j]);
      in_x.push_back(model_x[j]);
    }
    cv::solvePnPRefineLM(in_X, in_x, K, dist, rvec, tvec);
  }
  std::vector<cv::Point2f> projected, projected_alt;
  cv::projectPoints(X, rvec, tvec, K, dist, projected);
  cv::projectPoints(X_alt, rvec, tvec, K, dist, projected_alt);
  std::vector<char> flagged(X.size(), 0);
  int n_judged = 0, n_flagged = 0;  // among the keypoints still kept
  for (std::size_t k = 0; k < X.size(); ++k) {
    flagged[k] = cv::norm(projected[k] - x[k]) > s.reprojection_threshold_px &&
                 cv::norm(projected_alt[k] - x[k]) > s.reprojection_threshold_px;
    if (keep[idx[k]]) ++n_judged, n_flagged += flagged[k];
  }
  // A motion that would remove most of the frame is more likely wrong than the world, unless the camera's own
  // last motion confirmed it (then a person covering most of the image can go).
  const double max_share = from_prior ? std::max(s.max_removed_share, 1.0 - s.prior_min_share) : s.max_removed_share;
  if (n_flagged > max_share * static_cast<double>(n_judged)) return r;
  for (std::size_t k = 0; k < X.size(); ++k)
    if (flagged[k]) {
      keep[idx[k]] = 0;
      r.removed_points.push_back(x[k]);
      r.removed_motion.push_back(x[k] - projected[k]);
    }
  r.checked = true;
  r.removed = n_flagged;
  r.motion = RigidMotion{cv::Vec3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)),
                         cv::Vec3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2))};
  return r;
}

double flowConditioning(const cv::Mat& gray, cv::Point2f p, int half) {
  const int x0 = std::max(cvRound(p.x) - half, 1), x1 = std::min(cvRound(p.x) + half, gray.cols - 2);
  const int y0 = std::max(cvRound(p.y) - half, 1), y1 = std::min(cvRound(p.y) + half, gray.rows - 2);
  double gxx = 0, gxy = 0, gyy = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* r0 = gray.ptr<uint8_t>(y - 1);
    const uint8_t* r1 = gray.ptr<uint8_t>(y);
    const uint8_t* r2 = gray.ptr<uint8_t>(y + 1);
    for (int x = x0; x <= x1; ++x) {
      const double gx = 0.5 * (r1[x + 1] - r1[x - 1]), gy = 0.5 * (r2[x] - r0[x]);
      gxx += gx * gx, gxy += gx * gy, gyy += gy * gy;
    }
  }
  const double tr = gxx + gyy, det = gxx * gyy - gxy * gxy;
  if (tr <= 0) return 0;
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  return (0.5 * tr - disc) / (0.5 * tr + disc);
}

std::vector<Detection> movingRegions(const ReprojectionResult& result, const DynamicSettings& s, const cv::Mat& gray) {
  std::vector<Detection> out;
  if (s.moving_region_min_points <= 0 ||
      result.removed_points.size() < static_cast<std::size_t>(s.moving_region_min_points))
    return out;
  // Keypoints on edges are left out: their flow cannot see motion along the edge, so a static edge whose flow slid
  // along it looks like a group moving alike (the window frames of static_xyz did).
  const bool all = gray.empty() || s.moving_region_min_conditioning <= 0;
  std::vector<cv::Point2f> points, motion;
  for (std::size_t i = 0; i < result.removed_points.size(); ++i)
    if (all || flowConditioning(gray, result.removed_points[i]) >= s.moving_region_min_conditioning) {
      points.push_back(result.removed_points[i]);
      motion.push_back(result.removed_motion[i]);
    }
  const std::size_t n = points.size();
  if (n < static_cast<std::size_t>(s.moving_region_min_points)) return out;
  // Connected components of the "near and alike" graph (a few hundred points at most).
  std::vector<int> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const double link2 = s.moving_region_link_px * s.moving_region_link_px;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const cv::Point2f d = points[i] - points[j];
      if (d.dot(d) > link2) continue;
      const double mi = cv::norm(motion[i]), mj = cv::norm(motion[j]);
      if (cv::norm(motion[i] - motion[j]) > std::max(2.0, 0.5 * std::max(mi, mj))) continue;
      parent[root(static_cast<int>(i))] = root(static_cast<int>(j));
    }
  std::vector<std::vector<cv::Point2f>> groups(n);
  for (std::size_t i = 0; i < n; ++i) groups[root(static_cast<int>(i))].push_back(points[i]);
  const float m = static_cast<float>(s.moving_region_margin_px);
  for (const auto& g : groups) {
    if (static_cast<int>(g.size()) < s.moving_region_min_points) continue;
    Detection d;
    d.class_name = kMovingClass;
    d.score = 1.0f;
    d.box = grown(cv::Rect2f(cv::boundingRect(g)), m);
    out.push_back(d);
  }
  return out;
}

std::vector<char> regionsMovingWithCamera(const std::vector<Detection>& regions, const FlowTracks& flow,
                                          const cv::Mat& prev_depth, const cv::Mat& K, const cv::Mat& dist,
                                          const std::vector<cv::KeyPoint>& kps, const ReprojectionResult& camera,
                                          const DynamicSettings& s, std::vector<char>& consistent) {
  std::vector<char> with_camera(regions.size(), 0);
  consistent.assign(kps.size(), 0);
  if (!camera.checked || flow.empty() || prev_depth.empty() || s.region_release_share <= 0) return with_camera;
  std::vector<std::size_t> tracked;
  std::vector<cv::Point2f> prev;
  for (std::size_t i = 0; i < kps.size(); ++i)
    if (flow.valid[i]) tracked.push_back(i), prev.push_back(flow.prev[i]);
  std::vector<cv::Point3f> X, X_far;
  const std::vector<char> lifted =
      liftPrevious(prev_depth, prev, K, dist, X, s.depth_edge_both_sides ? &X_far : nullptr);
  if (X_far.empty()) X_far = X;  // judged at both depths of a depth edge, elsewhere at its one depth twice
  for (std::size_t k = 0; k < tracked.size(); ++k)
    if (lifted[k] == 1) X_far[k] = X[k];
  if (tracked.empty()) return with_camera;
  std::vector<cv::Point2f> near, far;
  const cv::Mat rvec(camera.motion.rvec), tvec(camera.motion.tvec);
  cv::projectPoints(X, rvec, tvec, K, dist, near);
  cv::projectPoints(X_far, rvec, tvec, K, dist, far);
  std::vector<int> judged(regions.size(), 0), off(regions.size(), 0);
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    if (!lifted[k]) continue;
    const std::size_t i = tracked[k];
    const cv::Point2f x = kps[i].pt;
    const bool on_motion =
        cv::norm(near[k] - x) <= s.reprojection_threshold_px || cv::norm(far[k] - x) <= s.reprojection_threshold_px;
    consistent[i] = on_motion;
    for (std::size_t r = 0; r < regions.size(); ++r)
      if (regions[r].box.contains(x)) ++judged[r], off[r] += !on_motion;
  }
  for (std::size_t r = 0; r < regions.size(); ++r)
    with_camera[r] =
        judged[r] >= std::max(1, s.moving_region_min_points) && off[r] <= s.region_release_share * judged[r];
  return with_camera;
}

}  // namespace ilslam
