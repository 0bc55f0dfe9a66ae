#pragma once
// FCL behind a plain interface (the FCL headers are heavy and stay in fcl_world.cpp).
//
// Entities are numbered robots 0..N-1, objects N..N+M-1, walls N+M..N+M+3 (+x, -x, +y, -y).

#include <memory>
#include <string>
#include <vector>

namespace analysis::collisions::detail {

struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

/// The signed distance of a pair: clearance (m) >= 0, or minus the penetration depth.
struct PairDistance {
  int a = 0, b = 0;  ///< a < b.
  double distance = 0;
  bool ok = true;    ///< False: FCL threw; `error` says what.
  std::string error;
};

struct WorldGeometry {
  int robots = 0, objects = 0;
  double robot_radius_m = 0, object_radius_m = 0;
  bool robot_box = false;  ///< Robots as footprint boxes instead of cylinders.
  double box_length_m = 0, box_width_m = 0;
  double arena_half_extent_m = 0;
};

class FclWorld {
 public:
  explicit FclWorld(const WorldGeometry& g);
  ~FclWorld();
  FclWorld(const FclWorld&) = delete;
  FclWorld& operator=(const FclWorld&) = delete;

  int num_entities() const;
  /// Radius (m) of a circle around the entity's centre that holds its shape (walls: 0).
  double bounding_radius(int entity) const;
  /// Moves robots and objects (sizes N and M) and refits the broadphase.
  void SetPoses(const std::vector<Pose2>& robots, const std::vector<Pose2>& objects);
  /// Every pair (wall-wall pairs excepted) whose AABBs are within `margin_m`, with its signed
  /// distance at the current poses; FCL exceptions are caught per pair.
  void QueryPairs(double margin_m, std::vector<PairDistance>& out);
  /// The signed distance of entities a and b at the given poses (walls ignore theirs).
  /// @throws std::exception from FCL.
  double DistanceAt(int a, const Pose2& pa, int b, const Pose2& pb) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace analysis::collisions::detail
