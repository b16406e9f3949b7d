#include "tactile/object_body.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

btVector3 ToBtVector(const Eigen::Vector3d& v) { return ToBt(v.x(), v.y(), v.z()); }

btMatrix3x3 ToBtMatrix(const Eigen::Matrix3d& m) {
  return btMatrix3x3(static_cast<btScalar>(m(0, 0)), static_cast<btScalar>(m(0, 1)),
                     static_cast<btScalar>(m(0, 2)), static_cast<btScalar>(m(1, 0)),
                     static_cast<btScalar>(m(1, 1)), static_cast<btScalar>(m(1, 2)),
                     static_cast<btScalar>(m(2, 0)), static_cast<btScalar>(m(2, 1)),
                     static_cast<btScalar>(m(2, 2)));
}

}  // namespace

PrincipalInertia ComputePrincipalInertia(const Eigen::Matrix3d& inertia) {
  PrincipalInertia result;
  const double scale = inertia.diagonal().cwiseAbs().maxCoeff();
  const double off_diagonal =
      std::max({std::abs(inertia(0, 1)), std::abs(inertia(0, 2)), std::abs(inertia(1, 2))});
  // Already principal (every bar with inserts on its axes): keep the object axes, so that the
  // body frame is only shifted, not rotated or relabelled.
  if (off_diagonal <= 1e-12 * scale) {
    result.moments = inertia.diagonal();
    return result;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  const Eigen::Matrix3d vectors = solver.eigenvectors();
  const Eigen::Vector3d values = solver.eigenvalues();
  // Assign to each object axis the eigenvector most aligned with it, so that the rotation is the
  // one closest to identity (x stays "along the bar").
  std::array<int, 3> column_for_axis{-1, -1, -1};
  std::array<bool, 3> used{false, false, false};
  for (int pass = 0; pass < 3; ++pass) {
    int best_axis = -1, best_column = -1;
    double best = -1;
    for (int axis = 0; axis < 3; ++axis) {
      if (column_for_axis[static_cast<std::size_t>(axis)] >= 0) continue;
      for (int column = 0; column < 3; ++column) {
        if (used[static_cast<std::size_t>(column)]) continue;
        if (std::abs(vectors(axis, column)) > best) {
          best = std::abs(vectors(axis, column));
          best_axis = axis;
          best_column = column;
        }
      }
    }
    column_for_axis[static_cast<std::size_t>(best_axis)] = best_column;
    used[static_cast<std::size_t>(best_column)] = true;
  }
  for (int axis = 0; axis < 3; ++axis) {
    const int column = column_for_axis[static_cast<std::size_t>(axis)];
    Eigen::Vector3d v = vectors.col(column);
    if (v[axis] < 0) v = -v;
    result.body_axes.col(axis) = v;
    result.moments[axis] = values[column];
  }
  if (result.body_axes.determinant() < 0) result.body_axes.col(2) *= -1;  // keep it a rotation
  return result;
}

btTransform ObjectBody::ObjectPose() const { return body->getWorldTransform() * body_from_object; }

btVector3 ObjectBody::CentreOfMassWorld() const { return body->getCenterOfMassPosition(); }

btVector3 ObjectBody::WorldToObject(const btVector3& world_point) const {
  return ObjectPose().invXform(world_point);
}

btVector3 ObjectBody::ObjectToWorld(const btVector3& object_point) const {
  return ObjectPose() * object_point;
}

void ObjectBody::Teleport(const btTransform& world_from_object) const {
  const btTransform pose = world_from_object * object_from_body;
  body->setWorldTransform(pose);
  body->setInterpolationWorldTransform(pose);
  body->setLinearVelocity(btVector3(0, 0, 0));
  body->setAngularVelocity(btVector3(0, 0, 0));
  body->setInterpolationLinearVelocity(btVector3(0, 0, 0));
  body->setInterpolationAngularVelocity(btVector3(0, 0, 0));
  body->clearForces();
  body->activate(true);
}

ObjectBody AddObjectBody(PhysicsWorld& world, const ObjectDescription& description,
                         const btTransform& world_from_object) {
  ValidateObjectDescription(description);
  const double mass = description.TotalMass();
  const PrincipalInertia principal = ComputePrincipalInertia(description.InertiaAboutCentreOfMass());

  ObjectBody result;
  result.description = description;
  result.object_from_body =
      btTransform(ToBtMatrix(principal.body_axes), ToBtVector(description.CentreOfMass()));
  result.body_from_object = result.object_from_body.inverse();

  const Eigen::Vector3d half = description.size / 2;
  auto box = std::make_unique<btBoxShape>(ToBtVector(half));
  box->setMargin(static_cast<btScalar>(std::min(kObjectCollisionMargin, 0.25 * half.minCoeff())));
  btCollisionShape* outer = world.AdoptShape(std::move(box));
  // One child: no AABB tree needed.
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false, 1);
  compound->addChildShape(result.body_from_object, outer);

  btRigidBody* body = world.AddRigidBody(std::move(compound), mass,
                                         world_from_object * result.object_from_body,
                                         description.friction);
  // AddRigidBody took Bullet's estimate (the compound's bounding box); the closed form replaces
  // it. The mass is unchanged, so the gravity force set when the body joined the world holds.
  body->setMassProps(static_cast<btScalar>(mass), ToBtVector(principal.moments));
  body->updateInertiaTensor();
  body->setContactStiffnessAndDamping(static_cast<btScalar>(description.contact_stiffness),
                                      static_cast<btScalar>(description.contact_damping));
  body->setActivationState(DISABLE_DEACTIVATION);
  result.body = body;
  return result;
}

btTransform PoseOnSurface(const ObjectDescription& description, double surface_z, double x,
                          double y, double yaw) {
  btTransform pose;
  pose.setIdentity();
  pose.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(yaw)));
  pose.setOrigin(ToBt(x, y, surface_z + description.size.z() / 2));
  return pose;
}

}  // namespace liftgym::tactile
