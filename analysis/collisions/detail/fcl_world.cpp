#include "analysis/collisions/detail/fcl_world.h"

#include <fcl/fcl.h>

#include <cmath>
#include <stdexcept>

namespace analysis::collisions::detail {

namespace {

// All shapes share one height and sit at z = 0: the 3-D distance is the planar one.
constexpr double kHeight = 0.2;
// Walls: boxes this thick outside the arena, long enough to close the corners.
constexpr double kWallThickness = 1.0;
// Distances below this (m) are confirmed by a contact query (see Impl::Signed).
constexpr double kTouching = 1e-6;

fcl::Transform3d ToTransform(const Pose2& p) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() << p.x, p.y, 0.0;
  X.linear() = Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

}  // namespace

struct FclWorld::Impl {
  WorldGeometry g;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> shapes;  // per entity
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;   // per entity
  std::vector<double> bounding;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  fcl::DistanceRequestd distance_request;
  fcl::CollisionRequestd collision_request;

  int Index(const fcl::CollisionObjectd* o) const {
    return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
  }

  // Signed distance of two geometries: FCL's distance where apart; where they overlap (FCL
  // returns -1 with the libccd solver) the penetration depth of a contact query. The signed-
  // distance request is avoided: Debian's libfcl asserts in it on touching cylinders. GJK's
  // distance returned ~1e-17 instead of -1 for cylinders overlapping by up to 0.2 mm with the
  // libccd solver (measured on greedy runs of eval_3L2M1H_4R), so near-zero distances ask the
  // contact query too. With GST_INDEP (below) the same poses, and overlaps of 4 um to 0.1 mm at
  // any heading, give -1 (measured on Debian's libfcl 0.7): the guard is kept for other builds,
  // and tests/analysis/collisions/audit_test.cpp (TheBoundariesOfContactAndPenetration) checks
  // the depths either way.
  double Signed(const fcl::CollisionGeometryd* ga, const fcl::Transform3d& Xa,
                const fcl::CollisionGeometryd* gb, const fcl::Transform3d& Xb) const {
    fcl::DistanceResultd dr;
    const double d = fcl::distance(ga, Xa, gb, Xb, distance_request, dr);
    if (d > kTouching) return d;
    fcl::CollisionResultd cr;
    fcl::collide(ga, Xa, gb, Xb, collision_request, cr);
    if (!cr.isCollision()) return std::max(d, 0.0);
    double depth = 0;
    for (std::size_t k = 0; k < cr.numContacts(); ++k) {
      depth = std::max(depth, cr.getContact(k).penetration_depth);
    }
    return -depth;
  }
};

FclWorld::FclWorld(const WorldGeometry& g) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.g = g;
  // Distances from FCL's own GJK (GST_INDEP) to 1e-9: the libccd solver ignores the tolerance
  // and was off by up to 2.8e-5 m on separated cylinders of a greedy run (8 of 203k pairs over
  // 1e-6; GST_INDEP: < 1e-9 on the same poses). Penetration depths stay with libccd's contact
  // query, exact for cylinders where GST_INDEP's was off by millimetres.
  w.distance_request.distance_tolerance = 1e-9;
  w.distance_request.gjk_solver_type = fcl::GST_INDEP;
  w.collision_request.num_max_contacts = 1;
  w.collision_request.enable_contact = true;
  for (int i = 0; i < g.robots; ++i) {
    if (g.robot_box) {
      w.shapes.push_back(std::make_shared<fcl::Boxd>(g.box_length_m, g.box_width_m, kHeight));
      w.bounding.push_back(0.5 * std::hypot(g.box_length_m, g.box_width_m));
    } else {
      w.shapes.push_back(std::make_shared<fcl::Cylinderd>(g.robot_radius_m, kHeight));
      w.bounding.push_back(g.robot_radius_m);
    }
  }
  for (int l = 0; l < g.objects; ++l) {
    w.shapes.push_back(std::make_shared<fcl::Cylinderd>(g.object_radius_m, kHeight));
    w.bounding.push_back(g.object_radius_m);
  }
  const double h = g.arena_half_extent_m, len = 2 * (h + kWallThickness);
  const double c = h + 0.5 * kWallThickness;
  const Pose2 wall_pose[4] = {{c, 0, 0}, {-c, 0, 0}, {0, c, 0}, {0, -c, 0}};
  for (int k = 0; k < 4; ++k) {
    if (k < 2) {
      w.shapes.push_back(std::make_shared<fcl::Boxd>(kWallThickness, len, kHeight));
    } else {
      w.shapes.push_back(std::make_shared<fcl::Boxd>(len, kWallThickness, kHeight));
    }
    w.bounding.push_back(0.0);
  }
  for (std::size_t e = 0; e < w.shapes.size(); ++e) {
    const int wall = static_cast<int>(e) - g.robots - g.objects;
    auto o = std::make_unique<fcl::CollisionObjectd>(
        w.shapes[e], wall >= 0 ? ToTransform(wall_pose[wall]) : fcl::Transform3d::Identity());
    o->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(e)));
    o->computeAABB();
    w.manager.registerObject(o.get());
    w.objects.push_back(std::move(o));
  }
  w.manager.setup();
}

FclWorld::~FclWorld() = default;

int FclWorld::num_entities() const { return static_cast<int>(impl_->objects.size()); }

double FclWorld::bounding_radius(int entity) const { return impl_->bounding.at(entity); }

void FclWorld::SetPoses(const std::vector<Pose2>& robots, const std::vector<Pose2>& objects) {
  Impl& w = *impl_;
  if (static_cast<int>(robots.size()) != w.g.robots ||
      static_cast<int>(objects.size()) != w.g.objects) {
    throw std::logic_error("FclWorld::SetPoses: pose counts differ from the world");
  }
  for (int i = 0; i < w.g.robots; ++i) {
    w.objects[i]->setTransform(ToTransform(robots[i]));
    w.objects[i]->computeAABB();
  }
  for (int l = 0; l < w.g.objects; ++l) {
    w.objects[w.g.robots + l]->setTransform(ToTransform(objects[l]));
    w.objects[w.g.robots + l]->computeAABB();
  }
  w.manager.update();
}

void FclWorld::QueryPairs(double margin_m, std::vector<PairDistance>& out) {
  out.clear();
  struct Data {
    const Impl* w;
    int first_wall;
    double margin;
    std::vector<PairDistance>* out;
  } data{impl_.get(), impl_->g.robots + impl_->g.objects, margin_m, &out};
  // Our callback visits every pair the tree does not prune and never lowers `dist` below the
  // margin: the tree then prunes exactly the pairs whose AABBs are farther apart than it (FCL's
  // default callbacks keep the running minimum and stop early).
  auto callback = [](fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata,
                     double& dist) {
    Data& d = *static_cast<Data*>(cdata);
    dist = d.margin;
    int a = d.w->Index(o1), b = d.w->Index(o2);
    if (a > b) std::swap(a, b);
    if (a >= d.first_wall) return false;  // wall-wall
    if (o1->getAABB().distance(o2->getAABB()) > d.margin) return false;
    PairDistance p;
    p.a = a;
    p.b = b;
    try {
      p.distance = d.w->Signed(o1->collisionGeometry().get(), o1->getTransform(),
                               o2->collisionGeometry().get(), o2->getTransform());
    } catch (const std::exception& e) {
      p.ok = false;
      p.error = e.what();
    }
    d.out->push_back(std::move(p));
    return false;
  };
  impl_->manager.distance(&data, callback);
}

double FclWorld::DistanceAt(int a, const Pose2& pa, int b, const Pose2& pb) const {
  const Impl& w = *impl_;
  const int first_wall = w.g.robots + w.g.objects;
  const fcl::Transform3d Xa = a >= first_wall ? w.objects[a]->getTransform() : ToTransform(pa);
  const fcl::Transform3d Xb = b >= first_wall ? w.objects[b]->getTransform() : ToTransform(pb);
  return w.Signed(w.shapes[a].get(), Xa, w.shapes[b].get(), Xb);
}

}  // namespace analysis::collisions::detail
