#pragma once

#include <memory>
#include <vector>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

namespace liftgym {

/// Solver settings of a Bullet world. Defaults follow the robotics practice reported for Bullet
/// (small step, many iterations): see shared/reference/hardware.md.
struct PhysicsSettings {
  double time_step_s = 1.0 / 240.0;
  int solver_iterations = 50;
  double gravity = 9.81;  ///< along -z, m/s^2
  bool split_impulse = true;
};

/// A Bullet multibody world and everything in it, owned in one place so that an env can throw
/// the whole world away and rebuild it on reset (Bullet keeps warm-starting caches in contact
/// manifolds; a fresh world is what makes episodes bitwise reproducible).
class PhysicsWorld {
 public:
  explicit PhysicsWorld(const PhysicsSettings& settings);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  btMultiBodyDynamicsWorld& world() { return *world_; }
  const PhysicsSettings& settings() const { return settings_; }

  /// Adds a rigid body with the given shape (owned by the world from now on). mass 0 makes it
  /// static. friction is this body's coefficient: Bullet multiplies the two bodies' values.
  btRigidBody* AddRigidBody(std::unique_ptr<btCollisionShape> shape, double mass,
                            const btTransform& pose, double friction);
  /// Takes ownership of a shape that a body or multibody link uses.
  btCollisionShape* AdoptShape(std::unique_ptr<btCollisionShape> shape);

  /// Advances by exactly one time step.
  void Step();
  double time_s() const { return time_s_; }

  /// Total contact force (N, world frame) that `from` (or, when null, everything) exerted on
  /// `on` during the last step: normal and both friction directions, impulses over the step.
  btVector3 ContactForce(const btCollisionObject* on, const btCollisionObject* from) const;

 private:
  PhysicsSettings settings_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  double time_s_ = 0.0;
};

inline btVector3 ToBt(double x, double y, double z) {
  return btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(z));
}

}  // namespace liftgym
