#include "tactile/tactile_cell.h"

#include <algorithm>
#include <cmath>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {

namespace {

constexpr int kArmLinks = 6;
constexpr int kPalmLink = 6;
constexpr int kLinkCount = 19;
constexpr double kMinTipForce = 15.0;  // N, Robotiq 3-Finger grip force range
constexpr double kMaxTipForce = 60.0;
// The dome and its sensor body ride on the shear joints: about 20 g each stage (chosen).
constexpr btScalar kShearLinkMass = 0.02f;
// Exploratory mode: B and C curled out of the way, A straight (shared/reference/hardware.md
// joint ranges: proximal up to 1.2218 rad, middle up to 1.5708 rad).
constexpr double kCurledProximal = 1.2;
constexpr double kCurledDistal = 1.5;

btVector3 Bt(const Eigen::Vector3d& v) { return ToBt(v.x(), v.y(), v.z()); }
Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btQuaternion BtQuat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                      static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w()));
}

Eigen::Isometry3d ToEigen(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  }
  out.translation() = Eig(t.getOrigin());
  return out;
}

// Diagonal inertia of a solid box with the given full extents.
btVector3 BoxInertia(double mass, double x, double y, double z) {
  return ToBt(mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12);
}

// Orientation of a finger's base frame in the palm frame: x toward the grasp centre (the
// closing direction), z along the approach axis, y the proximal joint axis.
Eigen::Matrix3d FingerBaseRotation(Finger f, double scissor) {
  const double toward = f == Finger::kA ? M_PI : 0.0;  // A closes toward -x, B and C toward +x
  const double turn = f == Finger::kB ? -scissor : (f == Finger::kC ? scissor : 0.0);
  return Eigen::AngleAxisd(toward + turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Vector3d FingerBasePosition(Finger f, const GripperGeometry& g) {
  switch (f) {
    case Finger::kA: return {g.finger_base_x, 0.0, g.finger_base_z};
    case Finger::kB: return {-g.finger_base_x, g.finger_base_y, g.finger_base_z};
    case Finger::kC: return {-g.finger_base_x, -g.finger_base_y, g.finger_base_z};
  }
  return {};
}

}  // namespace

IkSeededResult CellHardware::SolvePalmIk(const Eigen::Isometry3d& palm_world,
                                         const JointVector& seed) const {
  return kinematics().SolveIkClosestToSeed(config().robot_base.inverse() * palm_world, seed);
}

const char* FingerName(Finger finger) {
  switch (finger) {
    case Finger::kA: return "A";
    case Finger::kB: return "B";
    case Finger::kC: return "C";
  }
  return "?";
}

TactileCell::TactileCell(const TactileCellConfig& config) : config_(config) {
  PhysicsSettings settings;
  settings.time_step_s = config_.time_step_s;
  settings.solver_iterations = config_.solver_iterations;
  world_ = std::make_unique<PhysicsWorld>(settings);
  BuildTable();
  BuildRobot();
}

TactileCell::~TactileCell() {
  btMultiBodyDynamicsWorld& w = world_->world();
  for (auto& m : arm_motors_) w.removeMultiBodyConstraint(m.get());
  for (auto& m : proximal_motors_) w.removeMultiBodyConstraint(m.get());
  for (auto& m : distal_motors_) w.removeMultiBodyConstraint(m.get());
  for (auto& c : colliders_) w.removeCollisionObject(c.get());
  w.removeMultiBody(robot_.get());
}

void TactileCell::BuildTable() {
  constexpr double kHalf = 1.5, kThickness = 0.05;
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(ToBt(0, 0, -kThickness / 2));
  table_ = world_->AddRigidBody(std::make_unique<btBoxShape>(ToBt(kHalf, kHalf, kThickness / 2)),
                                0.0, pose, config_.table_friction);
}

void TactileCell::BuildRobot() {
  const Ur10Parameters& p = kinematics_.parameters();
  const GripperGeometry& g = config_.gripper;
  robot_ = std::make_unique<btMultiBody>(kLinkCount, static_cast<btScalar>(p.base_mass),
                                         ToBt(0.02, 0.02, 0.02), /*fixedBase=*/true,
                                         /*canSleep=*/false);
  robot_->setBaseWorldTransform(btTransform(BtQuat(config_.robot_base.linear()),
                                            Bt(config_.robot_base.translation())));
  robot_->setLinearDamping(0);
  robot_->setAngularDamping(0);
  robot_->setHasSelfCollision(false);

  // Arm: link i's frame is the joint frame J_i = F_{i-1} Rz(q_i) (F the DH frames), its centre
  // of mass halfway along the DH segment (a_i, 0, d_i) that leads to the next joint.
  std::array<Eigen::Vector3d, kArmLinks> com;
  for (int i = 0; i < kArmLinks; ++i) {
    const auto k = static_cast<std::size_t>(i);
    com[k] = Eigen::Vector3d(p.a[k] / 2, 0, p.d[k] / 2);
    const double len_x = std::abs(p.a[k]) + 0.1, len_z = std::abs(p.d[k]) + 0.1;
    const btVector3 inertia = BoxInertia(p.link_mass[k], len_x, 0.1, len_z);
    btQuaternion rot_parent_to_this(0, 0, 0, 1);
    btVector3 parent_com_to_pivot(0, 0, 0);
    if (i > 0) {
      const auto prev = k - 1;
      const Eigen::Matrix3d r_pc = Eigen::AngleAxisd(p.alpha[prev], Eigen::Vector3d::UnitX()).toRotationMatrix();
      rot_parent_to_this = BtQuat(r_pc.transpose());
      parent_com_to_pivot = Bt(Eigen::Vector3d(p.a[prev], 0, p.d[prev]) - com[prev]);
    }
    robot_->setupRevolute(i, static_cast<btScalar>(p.link_mass[k]), inertia, i - 1,
                          rot_parent_to_this, ToBt(0, 0, 1), parent_com_to_pivot, Bt(com[k]),
                          /*disableParentCollision=*/true);
  }
  // Palm, fixed to the flange (frame F_6 = J_5 Tz(d6) Rx(alpha6)).
  const Eigen::Vector3d palm_com(0, 0, g.palm_half_z);
  {
    const Eigen::Matrix3d r_pc = Eigen::AngleAxisd(p.alpha[5], Eigen::Vector3d::UnitX()).toRotationMatrix();
    robot_->setupFixed(kPalmLink, static_cast<btScalar>(g.palm_mass),
                       BoxInertia(g.palm_mass, 2 * g.palm_half_x, 2 * g.palm_half_y, 2 * g.palm_half_z),
                       kArmLinks - 1, BtQuat(r_pc.transpose()),
                       Bt(Eigen::Vector3d(p.a[5], 0, p.d[5]) - com[5]), Bt(palm_com), true);
  }
  const double t = g.link_half_thickness;
  for (Finger f : kFingers) {
    const Eigen::Matrix3d r_base = FingerBaseRotation(f, g.scissor_pinch);
    robot_->setupRevolute(ProximalLink(f), static_cast<btScalar>(g.proximal_mass),
                          BoxInertia(g.proximal_mass, 2 * t, 2 * t, g.proximal_length), kPalmLink,
                          BtQuat(r_base.transpose()), ToBt(0, 1, 0),
                          Bt(FingerBasePosition(f, g) - palm_com), ToBt(0, 0, g.proximal_length / 2), true);
    robot_->setupRevolute(DistalLink(f), static_cast<btScalar>(g.distal_mass),
                          BoxInertia(g.distal_mass, 2 * t, 2 * t, g.distal_length), ProximalLink(f),
                          btQuaternion(0, 0, 0, 1), ToBt(0, 1, 0), ToBt(0, 0, g.proximal_length / 2),
                          ToBt(0, 0, g.distal_length / 2), true);
    // The dome: its centre on the distal link's inner face, near the tip, free to shear along
    // the finger (z) and across it (y) on two spring joints.
    robot_->setupPrismatic(ShearAlongLink(f), kShearLinkMass, ToBt(1e-6, 1e-6, 1e-6), DistalLink(f),
                           btQuaternion(0, 0, 0, 1), ToBt(0, 0, 1),
                           ToBt(t, 0, g.distal_length / 2 - g.dome_radius), ToBt(0, 0, 0), true);
    robot_->setupPrismatic(DomeLink(f), kShearLinkMass, ToBt(1e-6, 1e-6, 1e-6), ShearAlongLink(f),
                           btQuaternion(0, 0, 0, 1), ToBt(0, 1, 0), ToBt(0, 0, 0), ToBt(0, 0, 0),
                           true);
  }
  robot_->finalizeMultiDof();
  world_->world().addMultiBody(robot_.get());

  // Colliders. The arm's links get shapes that collide with nothing (mask 0): in this cell they
  // never come near the object, and a multibody constraint (a joint motor) is only solved when
  // its link has a collider to carry the simulation island.
  auto add_collider = [&](int link, std::unique_ptr<btCollisionShape> shape, bool collides = true) {
    btCollisionShape* s = world_->AdoptShape(std::move(shape));
    auto collider = std::make_unique<btMultiBodyLinkCollider>(robot_.get(), link);
    collider->setCollisionShape(s);
    collider->setFriction(static_cast<btScalar>(config_.dome.friction));
    world_->world().addCollisionObject(
        collider.get(), btBroadphaseProxy::DefaultFilter,
        collides ? btBroadphaseProxy::AllFilter : 0);
    robot_->getLink(link).m_collider = collider.get();
    colliders_.push_back(std::move(collider));
    return colliders_.back().get();
  };
  for (int i = 0; i < kArmLinks; ++i) add_collider(i, std::make_unique<btSphereShape>(0.05f), false);
  add_collider(kPalmLink, std::make_unique<btBoxShape>(ToBt(g.palm_half_x, g.palm_half_y, g.palm_half_z)));
  for (Finger f : kFingers) {
    add_collider(ProximalLink(f), std::make_unique<btBoxShape>(ToBt(t, t, g.proximal_length / 2)));
    add_collider(DistalLink(f), std::make_unique<btBoxShape>(ToBt(t, t, g.distal_length / 2)));
    add_collider(ShearAlongLink(f), std::make_unique<btSphereShape>(0.002f), false);
    btMultiBodyLinkCollider* dome = add_collider(DomeLink(f), std::make_unique<btSphereShape>(static_cast<btScalar>(g.dome_radius)));
    dome->setContactStiffnessAndDamping(static_cast<btScalar>(config_.dome.stiffness),
                                        static_cast<btScalar>(config_.dome.damping));
  }

  // Motors: arm joints under their published effort limits; fingers under the tip force limit.
  const auto dt = static_cast<btScalar>(config_.time_step_s);
  for (int i = 0; i < kArmLinks; ++i) {
    auto motor = std::make_unique<btMultiBodyJointMotor>(
        robot_.get(), i, 0.0f, static_cast<btScalar>(p.effort_limit[static_cast<std::size_t>(i)]) * dt);
    // The servo never asks for more than the joint's published speed.
    motor->setRhsClamp(static_cast<btScalar>(p.velocity_limit[static_cast<std::size_t>(i)]));
    world_->world().addMultiBodyConstraint(motor.get());
    motor->finalizeMultiDof();  // sizes the constraint's Jacobian rows; Bullet needs it once
    arm_motors_.push_back(std::move(motor));
  }
  for (Finger f : kFingers) {
    const auto k = static_cast<std::size_t>(f);
    proximal_motors_[k] = std::make_unique<btMultiBodyJointMotor>(robot_.get(), ProximalLink(f), 0.0f, 0.0f);
    distal_motors_[k] = std::make_unique<btMultiBodyJointMotor>(robot_.get(), DistalLink(f), 0.0f, 0.0f);
    world_->world().addMultiBodyConstraint(proximal_motors_[k].get());
    world_->world().addMultiBodyConstraint(distal_motors_[k].get());
    proximal_motors_[k]->finalizeMultiDof();
    distal_motors_[k]->finalizeMultiDof();
    SetFingerTarget(f, 0.0, kMinTipForce);
  }
  SetArmJointsNow(JointVector::Zero());
}

void TactileCell::SetArmJointsNow(const JointVector& q) {
  for (int i = 0; i < kArmLinks; ++i) {
    robot_->setJointPos(i, static_cast<btScalar>(q[i]));
    robot_->setJointVel(i, 0);
  }
  for (Finger f : kFingers) {
    const auto k = static_cast<std::size_t>(f);
    robot_->setJointPos(ProximalLink(f), static_cast<btScalar>(proximal_targets_[k]));
    robot_->setJointVel(ProximalLink(f), 0);
  }
  for (Finger f : kFingers) {
    const double proximal = proximal_targets_[static_cast<std::size_t>(f)];
    robot_->setJointPos(DistalLink(f), static_cast<btScalar>(
                                           exploratory_ && f != Finger::kA ? kCurledDistal : -proximal));
    robot_->setJointVel(DistalLink(f), 0);
    for (int link : {ShearAlongLink(f), DomeLink(f)}) {
      robot_->setJointPos(link, 0);
      robot_->setJointVel(link, 0);
    }
  }
  SetArmJointTargets(q);
  UpdateDistalTargets();
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  robot_->forwardKinematics(world_to_local, local_origin);
  robot_->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
}

void TactileCell::SetArmJointTargets(const JointVector& q) {
  for (int i = 0; i < kArmLinks; ++i) {
    // Stiff position tracking: the motor's velocity target corrects the whole error over about
    // five steps, within the joint's effort limit.
    arm_motors_[static_cast<std::size_t>(i)]->setPositionTarget(static_cast<btScalar>(q[i]), 0.2f);
    arm_motors_[static_cast<std::size_t>(i)]->setVelocityTarget(0, 1.0f);
  }
}

JointVector TactileCell::ArmJointPositions() const {
  JointVector q;
  for (int i = 0; i < kArmLinks; ++i) q[i] = robot_->getJointPos(i);
  return q;
}

JointVector TactileCell::ArmJointVelocities() const {
  JointVector v;
  for (int i = 0; i < kArmLinks; ++i) v[i] = robot_->getJointVel(i);
  return v;
}

Eigen::Isometry3d TactileCell::LinkPose(int link) const {
  // Bullet's link frame sits at the centre of mass; undo the COM offset to get the joint frame.
  // The collider's transform is the one the world updates every step (m_cachedWorldTransform
  // only changes in forwardKinematics).
  const btTransform com = robot_->getLink(link).m_collider->getWorldTransform();
  // Bullet keeps the pivot-to-COM offset (in the link frame) in m_dVector.
  const btVector3 offset = robot_->getLink(link).m_dVector;
  btTransform joint_frame = com;
  joint_frame.setOrigin(com.getOrigin() - com.getBasis() * offset);
  return ToEigen(joint_frame);
}

Eigen::Isometry3d TactileCell::PalmPose() const { return LinkPose(kPalmLink); }

void TactileCell::SetFingerTarget(Finger finger, double proximal_angle, double max_force_n) {
  const GripperGeometry& g = config_.gripper;
  const auto k = static_cast<std::size_t>(finger);
  proximal_targets_[k] = std::clamp(proximal_angle, g.proximal_lower, g.proximal_upper);
  const double force = std::clamp(max_force_n, kMinTipForce, kMaxTipForce);
  const auto dt = static_cast<btScalar>(config_.time_step_s);
  // The tip force acts at about the finger's length from the proximal pivot.
  const double lever = g.proximal_length + g.distal_length;
  proximal_motors_[k]->setMaxAppliedImpulse(static_cast<btScalar>(force * lever) * dt);
  proximal_motors_[k]->setPositionTarget(static_cast<btScalar>(proximal_targets_[k]), 0.2f);
  proximal_motors_[k]->setVelocityTarget(0, 1.0f);
  distal_motors_[k]->setMaxAppliedImpulse(static_cast<btScalar>(2 * kMaxTipForce * g.distal_length) * dt);
  UpdateDistalTargets();
}

void TactileCell::SetExploratoryMode(bool exploratory) {
  exploratory_ = exploratory;
  if (exploratory) {
    SetFingerTarget(Finger::kA, 0.0, kMaxTipForce);
    SetFingerTarget(Finger::kB, kCurledProximal, kMaxTipForce);
    SetFingerTarget(Finger::kC, kCurledProximal, kMaxTipForce);
  }
  UpdateDistalTargets();
}

void TactileCell::UpdateDistalTargets() {
  for (Finger f : kFingers) {
    const auto k = static_cast<std::size_t>(f);
    if (!distal_motors_[k]) continue;
    double target = -robot_->getJointPos(ProximalLink(f));  // pinch: distal parallel to z
    if (exploratory_ && f != Finger::kA) target = kCurledDistal;
    distal_motors_[k]->setPositionTarget(static_cast<btScalar>(target), 0.5f);
    distal_motors_[k]->setVelocityTarget(0, 1.0f);
  }
}

double TactileCell::FingerAngle(Finger finger) const { return robot_->getJointPos(ProximalLink(finger)); }

double TactileCell::PinchAngleForGap(Finger finger, double half_gap) const {
  // Pinch mode keeps the distal link parallel to the approach axis, so only the proximal link's
  // swing moves the dome: its vertex lies L1 sin(theta) + t + r along the closing direction from
  // the pivot. The plane |x| = half_gap is (finger_base_x - half_gap) / cos(scissor) away along
  // that direction (the scissor turn tilts B's and C's closing planes).
  const GripperGeometry& g = config_.gripper;
  const double scissor = finger == Finger::kA ? 0.0 : g.scissor_pinch;
  const double reach = (g.finger_base_x - half_gap) / std::cos(scissor);
  const double vertex_offset = g.link_half_thickness + g.dome_radius;
  const double s = std::clamp((reach - vertex_offset) / g.proximal_length, -1.0, 1.0);
  return std::asin(s);
}

Eigen::Isometry3d TactileCell::SensorFrame(Finger finger) const {
  const btTransform dome = robot_->getLink(DomeLink(finger)).m_collider->getWorldTransform();
  const Eigen::Isometry3d d = ToEigen(dome);
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  // The dome faces the link's +x; x of the sensor frame runs along the finger. Re-orthonormalised:
  // Bullet's single-precision basis drifts by ~1e-7 per product.
  const Eigen::Vector3d normal = d.linear().col(0).normalized();
  const Eigen::Vector3d along = (d.linear().col(2) - normal.dot(d.linear().col(2)) * normal).normalized();
  frame.linear().col(2) = normal;
  frame.linear().col(0) = along;
  frame.linear().col(1) = normal.cross(along);
  frame.translation() = d.translation() + config_.gripper.dome_radius * normal;
  return frame;
}

const btCollisionObject* TactileCell::DomeCollider(Finger finger) const {
  return robot_->getLink(DomeLink(finger)).m_collider;
}

Eigen::Vector3d TactileCell::DomeForceWorld(Finger finger) const {
  return Eig(dome_forces_[static_cast<std::size_t>(finger)]);
}

Eigen::Vector3d TactileCell::DomeForceSensor(Finger finger) const {
  return -(SensorFrame(finger).linear().transpose() * DomeForceWorld(finger));
}

void TactileCell::ApplyShearSprings() {
  const auto k = static_cast<btScalar>(config_.dome.shear_stiffness);
  const auto c = static_cast<btScalar>(config_.dome.shear_damping);
  for (Finger f : kFingers) {
    for (int link : {ShearAlongLink(f), DomeLink(f)}) {
      // Explicit spring-damper: stable while dt sqrt(k / m) and c dt / m stay well below 2
      // (0.32 and 0.6 at 2000 N/m, 12 N s/m, 20 g, 1 ms).
      robot_->addJointTorque(link, -k * robot_->getJointPos(link) - c * robot_->getJointVel(link));
    }
  }
}

void TactileCell::Step() {
  UpdateDistalTargets();
  ApplyShearSprings();
  world_->Step();
  for (Finger f : kFingers) {
    dome_forces_[static_cast<std::size_t>(f)] = world_->ContactForce(DomeCollider(f), nullptr);
  }
}

}  // namespace liftgym::tactile
