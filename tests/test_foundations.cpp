// Thread and ownership discipline of the SLAM core (docs/slam.md, "Who writes the map"): tracking under the map's
// update lock, the last frame re-anchored to its reference keyframe, map maintenance only in local mapping, one
// insertion of each keyframe, and buffers of the caller never kept.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <opencv2/imgproc.hpp>

#include "dynamic/detections_file.hpp"
#include "dynamic/dynamic_filter.hpp"
#include "helpers/rendered_sequence.hpp"
#include "helpers/sensor.hpp"
#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/tum_dataset.hpp"
#include "map/map.hpp"
#include "mapping/local_mapper.hpp"
#include "sim/sequence.hpp"
#include "track/tracker.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

const cv::Rect kStrip(280, 0, 56, 480);  // a 56 px wide strip of the image: a few dozen keypoints

const fs::path& staticSequence() { return test::renderedSequence("static_xyz", 2.0); }

// A tracker on its own map, local mapping inline (processQueued), fed frames of the static sequence.
struct TrackerRig {
  SensorModel sensor = test::fr3Sensor();
  OrbExtractor orb;
  Map map;
  LocalMapper mapper{map, MappingSettings{}, false};
  Tracker tracker;
  TumDataset ds = TumDataset::open(staticSequence());

  explicit TrackerRig(const TrackingSettings& settings = {}) : tracker(map, mapper, settings) {}

  // Frame i of the sequence; `edit` may change its grey image and depth (and the stamp) before extraction.
  std::unique_ptr<Frame> frame(std::size_t i, std::uint64_t id,
                               const std::function<void(cv::Mat& gray, cv::Mat& depth, double& stamp)>& edit = {}) {
    RgbdFrame f = ds.load(i);
    cv::Mat gray;
    cv::cvtColor(f.rgb, gray, cv::COLOR_BGR2GRAY);
    if (edit) edit(gray, f.depth, f.timestamp);
    return std::make_unique<Frame>(id, f.timestamp, gray, f.depth, cv::Mat(), orb, &sensor);
  }

  // Frames 0 .. n-1, each tracked and its keyframe mapped; id is the next frame id.
  void trackFirstFrames(std::size_t n, std::uint64_t& id, Tracker::Result* last = nullptr) {
    for (std::size_t i = 0; i < n; ++i) {
      const Tracker::Result r = tracker.track(frame(i, id++));
      ASSERT_EQ(r.state, TrackingState::Ok);
      mapper.processQueued();
      if (last) *last = r;
    }
  }

  // n blind frames (a person right in front of the lens: black, with frame `depth_of`'s depth) 30 ms apart from
  // `first`, each weak; returns the last one's timestamp.
  double trackBlindFrames(int n, double first, std::size_t depth_of, std::uint64_t& id) {
    const cv::Mat depth = ds.load(depth_of).depth;
    double stamp = first;
    for (int k = 0; k < n; ++k) {
      stamp = first + 0.03 * k;
      auto f =
          std::make_unique<Frame>(id++, stamp, cv::Mat(480, 640, CV_8U, cv::Scalar(0)), depth, cv::Mat(), orb, &sensor);
      EXPECT_EQ(tracker.track(std::move(f)).state, TrackingState::Weak) << "blind frame " << k;
    }
    return stamp;
  }
};

}  // namespace

TEST(Foundations, TrackingHoldsTheMapUpdateLockForTheWholeFrame) {
  TrackerRig rig;
  ASSERT_EQ(rig.tracker.track(rig.frame(0, 0)).state, TrackingState::Ok);
  rig.mapper.processQueued();
  // While another thread (an optimisation writing its result) holds the lock, tracking must wait for it.
  std::unique_lock<std::mutex> held(rig.map.updateMutex());
  auto next = rig.frame(1, 1);
  auto tracking = std::async(std::launch::async, [&] { return rig.tracker.track(std::move(next)); });
  EXPECT_EQ(tracking.wait_for(std::chrono::milliseconds(300)), std::future_status::timeout)
      << "tracking ran while the map was being written";
  held.unlock();
  EXPECT_EQ(tracking.get().state, TrackingState::Ok);
}

TEST(Foundations, LastFrameFollowsItsReferenceKeyFrameWhenTheMapIsCorrected) {
  TrackerRig rig;
  std::uint64_t id = 0;
  ASSERT_NO_FATAL_FAILURE(rig.trackFirstFrames(4, id));
  // A correction (as a loop closure or a BA makes) moves the whole map by 20 cm: keyframes and points alike.
  Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
  G.translation() = Eigen::Vector3d(0.2, 0.0, -0.1);
  {
    std::lock_guard<std::mutex> lock(rig.map.updateMutex());
    for (const auto& kf : rig.map.keyFrames()) kf->setPose(kf->pose() * G.inverse());
    for (const auto& p : rig.map.mapPoints()) p->setPosition(G * p->position());
  }
  ASSERT_EQ(rig.tracker.track(rig.frame(4, id++)).state, TrackingState::Ok);
  // The camera moved a few millimetres between the frames: the velocity must say so, not the map's correction.
  ASSERT_TRUE(rig.tracker.velocity().has_value());
  EXPECT_LT(rig.tracker.velocity()->translation().norm(), 0.03);
}

TEST(Foundations, AVelocityIsMeasuredOnlyBetweenTwoMeasuredPoses) {
  TrackerRig rig;
  std::uint64_t id = 0;
  ASSERT_NO_FATAL_FAILURE(rig.trackFirstFrames(4, id));
  ASSERT_TRUE(rig.tracker.meanVelocity().has_value());
  const double speed = rig.tracker.meanVelocity()->translation().norm();
  ASSERT_GT(speed, 0.0);
  // A person right in front of the lens: blind frames, whose poses the motion model predicts with the mean motion,
  // decaying with time (tracking.predicted_velocity_decay_s): how the camera moves meanwhile is unknown.
  const double last_blind = rig.trackBlindFrames(5, rig.ds.load(4).timestamp, 4, id);
  ASSERT_FALSE(HasFailure());
  const double decayed =
      speed * std::exp(-(last_blind - rig.ds.load(3).timestamp) / TrackingSettings{}.predicted_velocity_decay_s);
  ASSERT_TRUE(rig.tracker.velocity().has_value());
  EXPECT_NEAR(rig.tracker.velocity()->translation().norm(), decayed, 1e-3 * speed);
  // The first measured pose after them: the difference to the last prediction is the prediction's error, not a
  // motion, so no velocity yet; the next measured frame gives one again.
  ASSERT_EQ(rig.tracker.track(rig.frame(10, id++)).state, TrackingState::Ok);
  EXPECT_FALSE(rig.tracker.velocity().has_value()) << "a velocity from a predicted pose";
  rig.mapper.processQueued();
  ASSERT_EQ(rig.tracker.track(rig.frame(11, id++)).state, TrackingState::Ok);
  ASSERT_TRUE(rig.tracker.velocity().has_value());
  EXPECT_LT(rig.tracker.velocity()->translation().norm(), 0.03);
}

TEST(Foundations, AWeakStretchPredictsWithTheMeanMotionNotTheLastOne) {
  // Frames 0-3, then frame 17: the last measured motion is 14 frames' worth (as a pose centimetres off makes it,
  // facing a flat wall), the mean of the last four about a third of it. A blind frame at frame 18's time is predicted
  // with the mean; the last motion would put it 14 frames' motion on, where the camera is not.
  TrackerRig rig;
  std::uint64_t id = 0;
  Tracker::Result third;  // frame 3
  ASSERT_NO_FATAL_FAILURE(rig.trackFirstFrames(4, id, &third));
  const Tracker::Result later = rig.tracker.track(rig.frame(17, id++));
  ASSERT_EQ(later.state, TrackingState::Ok);
  rig.mapper.processQueued();
  const double last_step = (later.T_cw.inverse().translation() - third.T_cw.inverse().translation()).norm();
  ASSERT_GT(last_step, 0.02) << "the sequence's camera must move";
  ASSERT_TRUE(rig.tracker.velocity().has_value() && rig.tracker.meanVelocity().has_value());
  const Eigen::Isometry3d mean = *rig.tracker.meanVelocity();
  EXPECT_LT(mean.translation().norm(), 0.6 * rig.tracker.velocity()->translation().norm());
  rig.trackBlindFrames(1, rig.ds.load(18).timestamp, 18, id);
  ASSERT_FALSE(HasFailure());
  const std::size_t n = rig.tracker.records().size();
  ASSERT_TRUE(rig.tracker.records().back().predicted);
  // Both as the map now puts them (local mapping may have moved the later frame's reference keyframe since).
  const Eigen::Isometry3d predicted = rig.tracker.recordPose(n - 1), from = rig.tracker.recordPose(n - 2);
  EXPECT_LT((predicted.translation() - (mean * from).translation()).norm(), 1e-9) << "not the mean motion's";
  const double step = (predicted.inverse().translation() - from.inverse().translation()).norm();
  EXPECT_LT(step, 0.6 * last_step) << "predicted with the last motion";
}

TEST(Foundations, AWeakStretchFollowsLaterCorrectionsOfBothItsEnds) {
  // Measured frames, five blind ones (predicted), a measured one again: the blind stretch's poses are interpolated
  // between the two measured ends. When the map later moves the keyframe one end is tracked against (local BA, a
  // loop), each interpolated pose must move by its share of the way from that end, not all as one with the other
  // end (which made a jump where the stretch began). The stretch ends back at frame 2's view, so that relocalisation
  // tracks the end against an early keyframe and the start (frame 55) against a later one.
  TrackerRig rig;
  std::uint64_t id = 0;
  constexpr std::size_t kStart = 55, kEnd = kStart + 6;
  ASSERT_NO_FATAL_FAILURE(rig.trackFirstFrames(kStart + 1, id));
  const double last_blind = rig.trackBlindFrames(5, rig.ds.load(kStart + 1).timestamp, kStart + 1, id);
  ASSERT_FALSE(HasFailure());
  auto back = rig.frame(2, id++);
  back->timestamp = last_blind + 0.06;
  ASSERT_EQ(rig.tracker.track(std::move(back)).state, TrackingState::Ok);
  const auto& records = rig.tracker.records();
  ASSERT_EQ(records.size(), kEnd + 1);
  KeyFrame* start_reference = records[kStart].reference;
  ASSERT_NE(start_reference, records[kEnd].reference) << "both ends on one keyframe: the test would show nothing";
  std::vector<Eigen::Vector3d> before;
  for (std::size_t k = 0; k < records.size(); ++k) before.push_back(rig.tracker.recordPose(k).inverse().translation());
  // The start's keyframe moves 10 cm along x (its camera centre, in the world).
  const Eigen::Vector3d shift(0.1, 0, 0);
  Eigen::Isometry3d moved = start_reference->poseInverse();
  moved.translation() += shift;
  start_reference->setPose(moved.inverse());
  ASSERT_NEAR((rig.tracker.recordPose(kStart).inverse().translation() - before[kStart] - shift).norm(), 0, 1e-6);
  for (std::size_t k = kStart + 1; k < kEnd; ++k) {
    const double share = records[k].interpolated_share;
    EXPECT_GT(share, 0);
    EXPECT_LT(share, 1);
    const Eigen::Vector3d moved_by = rig.tracker.recordPose(k).inverse().translation() - before[k];
    EXPECT_NEAR((moved_by - (1 - share) * shift).norm(), 0, 1e-6) << "record " << k << ", share " << share;
  }
  EXPECT_NEAR((rig.tracker.recordPose(kEnd).inverse().translation() - before[kEnd]).norm(), 0, 1e-9);
}

TEST(Foundations, AWeakFramesOwnPoseIsInterpolatedWithTheStretch) {
  // Measured frames 0-3; frame 4 seen only through a narrow strip (few inliers: weak, with a pose of its own); two
  // blind frames (predicted); frame 7 through the strip (weak with its own pose, found around the prediction); a
  // blind frame; frame 10 measured. The whole stretch takes the poses interpolated between frames 3 and 10: a weak
  // frame's own pose is no anchor (frame 7's, searched and bounded around a prediction that may be far off, confirms
  // the prediction; frame 4's measured worse than the interpolation too).
  // A good pose needs 60 inliers here, so that the strip's few dozen make a weak frame with a pose of its own.
  TrackingSettings settings;
  settings.min_local_map_inliers = 60;
  TrackerRig rig(settings);
  std::uint64_t id = 0;
  auto trackStrip = [&](std::size_t i, double stamp) {
    const Tracker::Result r = rig.tracker.track(rig.frame(i, id++, [&](cv::Mat& gray, cv::Mat&, double& t) {
      cv::Mat narrow(gray.size(), gray.type(), cv::Scalar(0));
      gray(kStrip).copyTo(narrow(kStrip));
      gray = narrow;
      t = stamp;
    }));
    EXPECT_EQ(r.state, TrackingState::Weak) << "strip of frame " << i << ": " << r.inliers << " inliers";
    EXPECT_FALSE(rig.tracker.records().back().predicted)
        << "strip of frame " << i << " must keep its own pose: " << r.inliers << " inliers";
    return rig.tracker.records().size() - 1;
  };
  ASSERT_NO_FATAL_FAILURE(rig.trackFirstFrames(4, id));
  const std::size_t first_strip = trackStrip(4, rig.ds.load(4).timestamp);
  double stamp = rig.trackBlindFrames(2, rig.ds.load(5).timestamp, 5, id);
  const std::size_t after_prediction = trackStrip(7, stamp + 0.03);
  stamp = rig.trackBlindFrames(1, stamp + 0.06, 8, id);
  ASSERT_FALSE(HasFailure());
  auto end = rig.frame(10, id++);
  end->timestamp = stamp + 0.03;
  ASSERT_EQ(rig.tracker.track(std::move(end)).state, TrackingState::Ok);
  const auto& records = rig.tracker.records();
  const std::size_t last = records.size() - 1;
  for (std::size_t k = first_strip; k < last; ++k) {
    EXPECT_EQ(records[k].interpolated_from, first_strip - 1) << "record " << k;
    EXPECT_EQ(records[k].interpolated_to, last) << "record " << k;
  }
  // Frame 7's trajectory pose is the interpolation between frame 3 and frame 10.
  const Eigen::Vector3d a = rig.tracker.recordPose(first_strip - 1).inverse().translation();
  const Eigen::Vector3d b = rig.tracker.recordPose(last).inverse().translation();
  const double share = records[after_prediction].interpolated_share;
  EXPECT_NEAR((rig.tracker.recordPose(after_prediction).inverse().translation() - ((1 - share) * a + share * b)).norm(),
              0, 1e-9);
}

TEST(Foundations, AViewHeldInRotationByFarPointsTracksWellWithFewMapPoints) {
  // The view through a window: most keypoints have no depth. Every frame has depth only in a 56 px strip, so the map
  // has a few dozen points in view (a good pose needs 60 here) and the rest of the keypoints become far points,
  // which hold the rotation. With tracking.good_with_far_inliers such frames track well and make keyframes, and so
  // new map points from the strip's depth. Without it they are weak (or relocalised) and make no keyframe: the map
  // never grows, and a camera turning on would run out of map points.
  struct Outcome {
    int weak = 0, keyframes = 0;
  };
  auto run = [](int good_with_far_inliers) {
    TrackingSettings settings;
    settings.min_local_map_inliers = 60;
    settings.min_init_depth_keypoints = 20;
    settings.good_with_far_inliers = good_with_far_inliers;
    TrackerRig rig(settings);
    Outcome out;
    for (std::size_t i = 0; i < rig.ds.size(); ++i) {
      const Tracker::Result r = rig.tracker.track(rig.frame(i, i, [](cv::Mat&, cv::Mat& depth, double&) {
        cv::Mat strip(depth.size(), depth.type(), cv::Scalar(0));
        depth(kStrip).copyTo(strip(kStrip));
        depth = strip;
      }));
      rig.mapper.processQueued();
      EXPECT_NE(r.state, TrackingState::Lost) << "frame " << i;
      if (i == 0) continue;  // the map's first keyframe
      out.weak += r.state == TrackingState::Weak;
      out.keyframes += r.keyframe;
      if (i == 2) {
        EXPECT_GE(r.far_inliers, 300) << "the rig must give far points";
      }
    }
    return out;
  };
  const Outcome counted = run(100);
  EXPECT_EQ(counted.weak, 0);
  EXPECT_GE(counted.keyframes, 2);
  const Outcome uncounted = run(0);
  EXPECT_GE(uncounted.weak, 10);
  EXPECT_EQ(uncounted.keyframes, 0);
}

TEST(Foundations, AViewWithoutDepthOrMapPointsKeepsItsRotationFromFarPointsAndIsNeverLost) {
  // Frames 0-3 with depth only in a 56 px strip (a small map there); then the strip is covered and no frame has any
  // depth: no map point in view, and only the far points (the keypoints without depth) are left. With
  // tracking.good_with_far_inliers they hold each frame's rotation at the predicted position, and weak tracking goes
  // on for as long as that lasts, well past weak_max_frames; without it tracking is lost after weak_max_frames.
  auto run = [](int good_with_far_inliers) {
    TrackingSettings settings;
    settings.min_init_depth_keypoints = 20;
    settings.good_with_far_inliers = good_with_far_inliers;
    TrackerRig rig(settings);
    int lost = 0, held = 0;
    for (std::size_t i = 0; i < rig.ds.size(); ++i) {
      const Tracker::Result r = rig.tracker.track(rig.frame(i, i, [i](cv::Mat& gray, cv::Mat& depth, double&) {
        cv::Mat kept(depth.size(), depth.type(), cv::Scalar(0));
        if (i < 4) depth(kStrip).copyTo(kept(kStrip));
        else gray(kStrip).setTo(0);
        depth = kept;
      }));
      rig.mapper.processQueued();
      if (i < 4) {
        EXPECT_EQ(r.state, TrackingState::Ok) << "frame " << i;
        continue;
      }
      lost += r.state == TrackingState::Lost;
      held += rig.tracker.records().back().rotation_held;
    }
    EXPECT_GT(static_cast<int>(rig.ds.size()), 4 + 1.5 * settings.weak_max_frames)
        << "the rig must outlast weak tracking";
    return std::make_pair(lost, held);
  };
  const auto [lost, held] = run(100);
  EXPECT_EQ(lost, 0);
  EXPECT_GE(held, 45);
  const auto [lost_without, held_without] = run(0);
  EXPECT_GE(lost_without, 10);
  EXPECT_EQ(held_without, 0);
}

TEST(Foundations, APoseFarFromTheMotionModelsPredictionIsNotTaken) {
  // Frames 0-3, then the sequence's last frame: the camera is there well over max_jump_m from where the motion
  // model puts it, further than a hand-held camera moves in one frame (what points on a person filling the view
  // pull the pose to). Without the bound the frame tracks; with it, it is weak and keeps the prediction (the mean
  // motion's).
  auto run = [](const TrackingSettings& settings, Eigen::Isometry3d* predicted_from) {
    TrackerRig rig(settings);
    std::uint64_t id = 0;
    Tracker::Result last;
    rig.trackFirstFrames(4, id, &last);
    EXPECT_TRUE(rig.tracker.meanVelocity().has_value());
    *predicted_from = rig.tracker.meanVelocity().value_or(Eigen::Isometry3d::Identity()) * last.T_cw;
    return rig.tracker.track(rig.frame(rig.ds.size() - 1, id++));
  };
  TrackingSettings unbounded;
  unbounded.max_jump_m = unbounded.max_jump_deg = 0;
  Eigen::Isometry3d prediction;
  const auto free = run(unbounded, &prediction);
  ASSERT_EQ(free.state, TrackingState::Ok);
  const double jump_m = (free.T_cw.inverse().translation() - prediction.inverse().translation()).norm();
  const TrackingSettings bounded;
  ASSERT_GT(jump_m, 1.5 * bounded.max_jump_m);
  const auto gated = run(bounded, &prediction);
  EXPECT_EQ(gated.state, TrackingState::Weak);
  EXPECT_LT((gated.T_cw.translation() - prediction.translation()).norm(), 1e-9) << "not the prediction";
}

TEST(Foundations, WithoutAVelocityAPoseFarFromTheLastOneIsNotTaken) {
  // The first measured pose after a weak stretch gives no velocity (AVelocityIsMeasuredOnlyBetweenTwoMeasuredPoses),
  // so the next frame has no motion model's prediction: it is predicted where the camera was last seen, and a pose
  // far from there (points on a person filling the view pulled it) is refused as well. Frames 0-3, two blind frames,
  // frame 10, then the sequence's last frame, well over max_jump_m away.
  struct Outcome {
    Tracker::Result result;
    Eigen::Isometry3d last_pose;  // frame 10's, as the map puts it when the last frame is tracked
    bool had_velocity = true;
  };
  auto run = [](const TrackingSettings& settings) {
    TrackerRig rig(settings);
    std::uint64_t id = 0;
    Outcome out;
    rig.trackFirstFrames(4, id);
    rig.trackBlindFrames(2, rig.ds.load(4).timestamp, 4, id);
    EXPECT_EQ(rig.tracker.track(rig.frame(10, id++)).state, TrackingState::Ok);
    rig.mapper.processQueued();
    out.had_velocity = rig.tracker.velocity().has_value();
    out.result = rig.tracker.track(rig.frame(rig.ds.size() - 1, id++));
    out.last_pose = rig.tracker.recordPose(rig.tracker.records().size() - 2);
    return out;
  };
  TrackingSettings unbounded;
  unbounded.max_jump_m = unbounded.max_jump_deg = 0;
  const Outcome free = run(unbounded);
  ASSERT_FALSE(free.had_velocity) << "the rig must reach the frame without a velocity";
  ASSERT_EQ(free.result.state, TrackingState::Ok);
  const double jump_m = (free.result.T_cw.inverse().translation() - free.last_pose.inverse().translation()).norm();
  const TrackingSettings bounded;
  ASSERT_GT(jump_m, 1.5 * bounded.max_jump_m);
  const Outcome gated = run(bounded);
  EXPECT_EQ(gated.result.state, TrackingState::Weak);
  EXPECT_LT((gated.result.T_cw.translation() - gated.last_pose.translation()).norm(), 1e-9) << "not the last pose";
}

TEST(Foundations, PointsOnMovingObjectsAreCulledByLocalMappingNotByTracking) {
  TrackerRig rig;
  ASSERT_EQ(rig.tracker.track(rig.frame(0, 0)).state, TrackingState::Ok);
  rig.mapper.processQueued();
  auto p = rig.map.mapPoints().front();
  for (int k = 0; k < 3; ++k) p->increaseDynamic();
  ASSERT_TRUE(MapPoint::onMovingObject(*p));
  rig.mapper.requestCull(p);
  EXPECT_FALSE(p->isBad()) << "the request alone must not change the map";
  // The next keyframe's processing culls it.
  std::uint64_t id = 1;
  for (std::size_t i = 1; i < rig.ds.size() && rig.mapper.stats().keyframes_processed < 2; ++i) {
    rig.tracker.track(rig.frame(i, id++));
    rig.mapper.processQueued();
  }
  ASSERT_GE(rig.mapper.stats().keyframes_processed, 2u);
  EXPECT_TRUE(p->isBad());
  EXPECT_EQ(rig.mapper.stats().points_culled_dynamic, 1u);
}

TEST(Foundations, KeyFramesEnterTheMapOnceThroughLocalMapping) {
  TrackerRig rig;
  ASSERT_EQ(rig.tracker.track(rig.frame(0, 0)).state, TrackingState::Ok);
  EXPECT_EQ(rig.map.keyFrameCount(), 0u) << "tracking inserted the keyframe itself";
  rig.mapper.processQueued();
  EXPECT_EQ(rig.map.keyFrameCount(), 1u);
  EXPECT_THROW(rig.map.addKeyFrame(rig.map.keyFrames().front()), std::logic_error);
}

TEST(Foundations, CallerMayReuseItsImageBuffers) {
  // Dynamic removal on with the sim's boxes of two walkers (the epipolar and reprojection checks read the previous
  // frame's depth and image): the same frames given in fresh images and in one reused buffer, overwritten after
  // each call as a camera driver's decode buffer is, must give the same trajectory bit for bit.
  static test::TempDir dir;
  sim::SimOptions o;
  sim::applyPreset("walking_xyz", o);
  o.seconds = 1.5;
  sim::renderSequence(o, dir.path());
  const auto ds = TumDataset::open(dir.path());
  const DetectionsFile boxes = DetectionsFile::read(dir.path() / "detections.txt");
  auto run = [&](bool reuse) {
    SystemSettings s;
    s.deterministic = true;
    System system(s);
    cv::Mat rgb_buffers[2], depth_buffers[2];  // a driver's double buffer: each reused two frames later
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const RgbdFrame f = ds.load(i);
      const auto dets = boxes.at(f.timestamp);
      FrameInput in;
      in.detections = &dets;
      if (!reuse) {
        system.track(f.rgb, f.depth, f.timestamp, in);
        continue;
      }
      cv::Mat &rgb = rgb_buffers[i % 2], &depth = depth_buffers[i % 2];
      f.rgb.copyTo(rgb);
      f.depth.copyTo(depth);
      system.track(rgb, depth, f.timestamp, in);
      rgb.setTo(cv::Scalar(0, 0, 0));  // the driver starts decoding into it again
      depth.setTo(cv::Scalar(0));
    }
    system.shutdown();
    return system.cameraTrajectory();
  };
  const Trajectory fresh = run(false), reused = run(true);
  ASSERT_EQ(fresh.size(), reused.size());
  ASSERT_GT(fresh.size(), 35u);
  for (std::size_t i = 0; i < fresh.size(); ++i) EXPECT_EQ(fresh[i].translation, reused[i].translation) << i;
}

TEST(Foundations, ReprojectionCheckReadsThePreviousMaskOnlyInsideIt) {
  // The previous mask is a view into a larger image whose row below the view is all dynamic: a lookup that rounds
  // a flow position of 479.6 to row 480 reads that row and takes every point for dynamic.
  cv::Mat big(481, 640, CV_8U, cv::Scalar(0));
  big.row(480).setTo(255);
  const cv::Mat prev_mask = big.rowRange(0, 480);
  const cv::Mat prev_depth(482, 640, CV_32F, cv::Scalar(2.0f));
  const PinholeCamera cam = tumCameraPreset("fr3");
  std::vector<cv::KeyPoint> kps;
  FlowTracks flow;
  for (int k = 0; k < 40; ++k) {
    const float x = 20.0f + 15.0f * k;
    kps.emplace_back(cv::Point2f(x, 479.6f), 7.0f);
    flow.prev.emplace_back(x, 479.6f);
    flow.valid.push_back(1);
  }
  std::vector<char> keep(kps.size(), 1);
  const ReprojectionResult r =
      reprojectionCheck(flow, prev_depth, prev_mask, cam.cameraMatrix(), cv::Mat(), kps, keep, DynamicSettings{});
  EXPECT_EQ(r.matches, 40) << "points outside the previous mask's rows were taken for dynamic";
}
