#pragma once
// The map: all keyframes, map points and map lines. It owns them (shared_ptr); culled ones are marked bad and leave the
// active sets, but keyframes are kept alive until the map goes, so raw KeyFrame* links in observations and graphs
// never dangle and culled keyframes can still be placed in the trajectory through their parents.
#include <atomic>
#include <mutex>
#include <set>
#include <vector>

#include "map/keyframe.hpp"
#include "map/map_line.hpp"
#include "map/map_point.hpp"

namespace ilslam {

class Map {
 public:
  void addKeyFrame(const KeyFramePtr& kf);
  void addMapPoint(const MapPointPtr& p);
  void eraseMapPoint(const MapPointPtr& p);
  void eraseKeyFrame(const KeyFramePtr& kf);
  std::vector<KeyFramePtr> keyFrames() const;     // active, ordered by id
  std::vector<KeyFramePtr> allKeyFrames() const;  // including culled ones, ordered by id
  std::vector<MapPointPtr> mapPoints() const;
  std::size_t keyFrameCount() const;
  std::size_t mapPointCount() const;
  void addMapLine(const MapLinePtr& l);
  void eraseMapLine(const MapLinePtr& l);
  std::vector<MapLinePtr> mapLines() const;  // ordered by id
  std::size_t mapLineCount() const;
  KeyFramePtr find(const KeyFrame* kf) const;
  void clear();

  std::uint64_t nextKeyFrameId() { return next_kf_id_++; }
  std::uint64_t nextMapPointId() { return next_point_id_++; }
  std::uint64_t nextMapLineId() { return next_line_id_++; }
  // The atlas: every keyframe carries the id of its map (KeyFrame::mapId). Map 0 is the first; tracking takes a new
  // id when it starts a new map after a loss, and a merge moves a map's keyframes into an older map.
  int newMapId() { return next_map_id_++; }
  int mapsCreated() const { return next_map_id_.load(); }
  // Maps of the atlas now: the distinct map ids of the active keyframes (a loaded file's maps included, merged ones
  // gone).
  std::size_t atlasMapCount() const;
  // Counters past loaded content (a map file's ids); never lowers them.
  void reserveIds(std::uint64_t keyframe, std::uint64_t point, std::uint64_t line, int map);
  // The ids the counters give next, without taking them (a map file stores them).
  std::uint64_t peekNextKeyFrameId() const { return next_kf_id_.load(); }
  std::uint64_t peekNextMapPointId() const { return next_point_id_.load(); }
  std::uint64_t peekNextMapLineId() const { return next_line_id_.load(); }

  // Held exclusively while an optimisation writes its results, shared by tracking while it reads the map.
  std::mutex& updateMutex() { return update_mutex_; }

 private:
  mutable std::mutex mutex_;
  std::mutex update_mutex_;
  std::map<std::uint64_t, KeyFramePtr> keyframes_, all_keyframes_;
  std::set<MapPointPtr> points_;
  std::map<std::uint64_t, MapLinePtr> lines_;
  std::atomic<std::uint64_t> next_kf_id_{0}, next_point_id_{0}, next_line_id_{0};
  std::atomic<int> next_map_id_{1};
};

}  // namespace ilslam
