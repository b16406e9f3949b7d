// An ObjectDescription built into a liftgym::PhysicsWorld as one Bullet rigid body.
//
// Include as "tactile/object_body.h" with <project>/env on the include path.
//
// Bullet integrates a rigid body about the origin of its own frame and assumes that frame's axes
// are principal axes of inertia (it stores only a diagonal local inertia). So the body frame is
// placed at the object's CoM with its principal axes, and the outer box is a child of a
// btCompoundShape offset back to the geometric centre. The inserts are mass only: the outer box
// is the whole collision geometry. Mass and principal moments are set from the closed form of
// ObjectDescription, not from Bullet's bounding-box estimate for compounds.
//
// Frames: "object" = geometric centre, axes along the edges (see object_description.h);
// "body" = Bullet's rigid-body frame (CoM, principal axes).
#pragma once

#include <Eigen/Dense>
#include <btBulletDynamicsCommon.h>

#include "liftgym/env/physics_world.h"
#include "tactile/object_description.h"

namespace liftgym::tactile {

/// Collision margin of the object's box (m). Bullet's default of 0.04 m exceeds the half width of
/// the bars (19 mm for object 1); a box's margin is inside its extents, so the outer size is kept.
inline constexpr double kObjectCollisionMargin = 0.001;

/// Principal axes of an object: body_axes columns are the principal directions in object-frame
/// coordinates (a proper rotation), moments the principal moments about the CoM (kg m^2).
/// When the tensor is diagonal the axes are the object axes (identity); otherwise the rotation
/// closest to identity among the eigenvector bases is chosen.
struct PrincipalInertia {
  Eigen::Matrix3d body_axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d moments = Eigen::Vector3d::Zero();
};
PrincipalInertia ComputePrincipalInertia(const Eigen::Matrix3d& inertia_about_com);

/// One object in a world. Copyable handle; the body is owned by the PhysicsWorld.
struct ObjectBody {
  btRigidBody* body = nullptr;
  /// Pose of the body frame in the object frame (translation = CoM in object coordinates).
  btTransform object_from_body;
  /// Its inverse: pose of the object frame in the body frame.
  btTransform body_from_object;
  ObjectDescription description;

  /// Pose of the object frame (geometric centre) in the world.
  btTransform ObjectPose() const;
  /// World position of the centre of mass (the body origin).
  btVector3 CentreOfMassWorld() const;
  /// A world point in object-frame coordinates, and back.
  btVector3 WorldToObject(const btVector3& world_point) const;
  btVector3 ObjectToWorld(const btVector3& object_point) const;
  /// Moves the object so that its object frame is at world_from_object, at rest.
  void Teleport(const btTransform& world_from_object) const;
};

/// Validates the description (ValidateObjectDescription) and adds it to the world with the
/// object frame at world_from_object: a btCompoundShape holding the outer box, mass and
/// principal inertia from the closed form, the description's friction, and soft contact via
/// setContactStiffnessAndDamping. Deactivation is disabled (a resting object keeps reporting
/// contact forces).
ObjectBody AddObjectBody(PhysicsWorld& world, const ObjectDescription& description,
                         const btTransform& world_from_object);

/// Pose of the object frame for the object lying on a horizontal surface at height surface_z
/// (its bottom face on the surface), centre at (x, y), main axis turned by yaw about +z.
btTransform PoseOnSurface(const ObjectDescription& description, double surface_z, double x,
                          double y, double yaw = 0.0);

}  // namespace liftgym::tactile
