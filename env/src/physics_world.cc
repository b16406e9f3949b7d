#include "liftgym/env/physics_world.h"

namespace liftgym {

PhysicsWorld::PhysicsWorld(const PhysicsSettings& settings)
    : settings_(settings),
      collision_config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(collision_config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btMultiBodyConstraintSolver>()),
      world_(std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                        solver_.get(), collision_config_.get())) {
  world_->setGravity(ToBt(0, 0, -settings_.gravity));
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = settings_.solver_iterations;
  info.m_splitImpulse = settings_.split_impulse ? 1 : 0;
  // Two friction directions so that both lateral impulses are solved and reported.
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  info.m_timeStep = static_cast<btScalar>(settings_.time_step_s);
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& body : bodies_) world_->removeRigidBody(body.get());
  for (int i = world_->getNumMultibodies() - 1; i >= 0; --i) {
    world_->removeMultiBody(world_->getMultiBody(i));
  }
}

btCollisionShape* PhysicsWorld::AdoptShape(std::unique_ptr<btCollisionShape> shape) {
  shapes_.push_back(std::move(shape));
  return shapes_.back().get();
}

btRigidBody* PhysicsWorld::AddRigidBody(std::unique_ptr<btCollisionShape> shape, double mass,
                                        const btTransform& pose, double friction) {
  btCollisionShape* s = AdoptShape(std::move(shape));
  btVector3 inertia(0, 0, 0);
  if (mass > 0) s->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), nullptr, s, inertia);
  info.m_startWorldTransform = pose;
  info.m_friction = static_cast<btScalar>(friction);
  auto body = std::make_unique<btRigidBody>(info);
  if (mass > 0) body->setActivationState(DISABLE_DEACTIVATION);
  world_->addRigidBody(body.get());
  bodies_.push_back(std::move(body));
  return bodies_.back().get();
}

void PhysicsWorld::Step() {
  const auto dt = static_cast<btScalar>(settings_.time_step_s);
  // maxSubSteps = 0: exactly one internal step of dt, no interpolation.
  world_->stepSimulation(dt, 0, dt);
  time_s_ += settings_.time_step_s;
}

btVector3 PhysicsWorld::ContactForce(const btCollisionObject* on,
                                     const btCollisionObject* from) const {
  btVector3 total(0, 0, 0);
  const auto inv_dt = static_cast<btScalar>(1.0 / settings_.time_step_s);
  btDispatcher* dispatcher = world_->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    btScalar sign;
    if (manifold->getBody0() == on && (!from || manifold->getBody1() == from)) {
      sign = 1;  // the solver's impulses act on body 0 (A) along the stored directions
    } else if (manifold->getBody1() == on && (!from || manifold->getBody0() == from)) {
      sign = -1;
    } else {
      continue;
    }
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      btVector3 impulse = pt.m_normalWorldOnB * pt.m_appliedImpulse +
                          pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                          pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      total += sign * impulse * inv_dt;
    }
  }
  return total;
}

}  // namespace liftgym
