// Pinch lifts of the catalogue objects in the simulated tactile cell, against the shape of Fig. 3
// of the tactile centre-of-mass paper (shared/papers/tactile-com-exploration.md) and the statics
// of the three-point pinch (shared/reference/paper-results.md):
//   A opposite the midpoint of B and C, B and C at +-d along the main axis, CoM at offset r,
//   no table support:  f_A = m g / 2,  f_B + f_C = m g / 2,  f_B - f_C = m g r / d;
//   no linear slip while the grasp force at A exceeds m g / (2 mu).
// Expected values come from these closed forms and the paper's threshold delta = 0.9, never
// from what the simulation printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tactile/object_body.h"
#include "tactile/object_description.h"
#include "tactile/primitives.h"
#include "tactile/signal_stats.h"
#include "tactile/tactile_cell.h"

namespace liftgym::tactile {
namespace {

constexpr double kG = 9.81;
constexpr double kDelta = 0.9;        // the paper's rho threshold (Sec. III-B-2)
constexpr double kLiftHeight = 0.03;  // dh, the paper's 30 mm
// Grasp force requested at A, as a multiple of the slip limit m g / (2 mu).
constexpr double kGraspForceMargin = 2.0;
// The grasp actually held during the hold must stay this far above the slip limit for the lift
// to test the object rather than the grasp ("comfortably above").
constexpr double kHeldForceMargin = 1.25;

struct PinchLift {
  LiftResult result;
  std::array<double, 3> hold_lifting_force{};  // mean over the hold (N): A, B, C
  double rho_bc = 0.0;
  double mg = 0.0;
  double slip_limit = 0.0;  // m g / (2 mu) (N)
};

// Lifts `object`, lying on the table with its main axis along world +x, at `offset_from_com`
// (m along the axis from its true CoM; positive toward finger B's side).
PinchLift LiftAtOffsetFromCom(const ObjectDescription& object, double offset_from_com) {
  TactileCell cell;
  constexpr double kCentreX = 0.75;
  const ObjectBody body =
      AddObjectBody(cell.world(), object, PoseOnSurface(object, 0.0, kCentreX, 0.0, 0.0));
  const Eigen::Vector2d grasp_xy(kCentreX + object.CentreOfMass().x() + offset_from_com, 0.0);

  JointVector home;
  home << 0, -1.2, 1.6, -1.97, -1.57, 0;
  const IkSeededResult start =
      cell.kinematics().SolveIkClosestToSeed(Primitives::PalmDown(grasp_xy, 0.0, 0.3), home);
  EXPECT_TRUE(start.ok());
  if (start.ok()) cell.SetArmJointsNow(*start.q);

  PinchLift out;
  out.mg = object.TotalMass() * kG;
  // Bullet multiplies the two bodies' coefficients; the domes carry DomeContact::friction.
  const double mu = object.friction * cell.config().dome.friction;
  out.slip_limit = out.mg / (2 * mu);

  Primitives primitives(cell);
  primitives.set_truth_object(body.body);
  LiftRequest request;
  request.grasp_xy = grasp_xy;
  request.axis_theta = 0.0;
  request.grasp_height = object.size.z() / 2;
  request.half_width = object.size.y() / 2;
  request.grasp_force = kGraspForceMargin * out.slip_limit;
  request.lift_height = kLiftHeight;
  out.result = primitives.Lift(request);

  const std::vector<ForceSample>& s = out.result.lift_samples;
  if (s.size() < 2) return out;
  std::vector<double> fb, fc;
  for (const ForceSample& sample : s) {
    fb.push_back(sample.on_object_world[static_cast<std::size_t>(Finger::kB)].z());
    fc.push_back(sample.on_object_world[static_cast<std::size_t>(Finger::kC)].z());
  }
  out.rho_bc = PearsonCorrelation(fb, fc);
  const auto hold = std::min(
      s.size(), static_cast<std::size_t>(std::lround(request.hold_s / cell.config().time_step_s)));
  for (std::size_t i = s.size() - hold; i < s.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      out.hold_lifting_force[k] += s[i].on_object_world[k].z() / static_cast<double>(hold);
    }
  }
  return out;
}

std::string Describe(const std::string& name, double offset, const PinchLift& lift) {
  char text[400];
  std::snprintf(text, sizeof text,
                "%s at CoM%+.0f mm: rho_BC %.3f | hold f_A %.3f f_B %.3f f_C %.3f N "
                "(m g/2 = %.3f) | N_A held %.2f N (slip limit %.2f) | rise %.1f mm tilt %.2f deg%s%s",
                name.c_str(), offset * 1e3, lift.rho_bc, lift.hold_lifting_force[0],
                lift.hold_lifting_force[1], lift.hold_lifting_force[2], lift.mg / 2,
                lift.result.normal_force[0], lift.slip_limit, lift.result.object_rise * 1e3,
                lift.result.object_tilt * 180 / M_PI, lift.result.failure.empty() ? "" : " | ",
                lift.result.failure.c_str());
  return text;
}

// Fig. 3: rho_BC is high when the lift passes through the CoM and falls away from it; 40 mm
// and 80 mm are beyond d = 36 mm, where the statics need one of B and C to push down.
TEST(TactileObjects, RhoBcOfObject1PeaksAtTheCentreOfMass) {
  const ObjectDescription object = LoadBuiltinObject("object01");
  const PinchLift at_com = LiftAtOffsetFromCom(object, 0.0);
  std::printf("%s\n", Describe(object.name, 0.0, at_com).c_str());
  ASSERT_TRUE(at_com.result.reachable) << at_com.result.failure;
  EXPECT_TRUE(at_com.result.reached_height) << Describe(object.name, 0.0, at_com);
  EXPECT_GE(at_com.rho_bc, kDelta) << Describe(object.name, 0.0, at_com);
  for (double offset : {-0.08, -0.04, 0.04, 0.08}) {
    const PinchLift off = LiftAtOffsetFromCom(object, offset);
    const std::string what = Describe(object.name, offset, off);
    std::printf("%s\n", what.c_str());
    ASSERT_TRUE(off.result.reachable) << what;
    EXPECT_LT(off.rho_bc, kDelta) << what;
    if (std::abs(offset) < 0.05) {
      EXPECT_GT(at_com.rho_bc, off.rho_bc) << what;
    }
  }
}

std::vector<std::string> TableIObjectNames() {
  std::vector<std::string> names;
  for (const std::string& name : BuiltinObjectNames()) {
    if (name.rfind("object", 0) == 0) names.push_back(name);
  }
  return names;
}

class TableIObject : public ::testing::TestWithParam<std::string> {};

// Every stiffness and texture class of Fig. 4: a pinch lift through the CoM with twice the slip
// limit raises the object level, and the fingers share its weight as the statics say.
TEST_P(TableIObject, PinchLiftAtTheCentreOfMassMatchesTheStatics) {
  const ObjectDescription object = LoadBuiltinObject(GetParam());
  const PinchLift lift = LiftAtOffsetFromCom(object, 0.0);
  const std::string what = Describe(object.name, 0.0, lift) + " | S " +
                           std::string(object.stiffness_class ? Label(*object.stiffness_class) : "?") +
                           " T " + std::string(object.texture_class ? Label(*object.texture_class) : "?");
  std::printf("%s\n", what.c_str());
  SCOPED_TRACE(what);
  ASSERT_TRUE(lift.result.reachable) << lift.result.failure;
  ASSERT_TRUE(lift.result.contact) << lift.result.failure;
  // The premise: the grasp that was held, not only the one requested, beats linear slip.
  EXPECT_GE(lift.result.normal_force[0], kHeldForceMargin * lift.slip_limit);

  EXPECT_GE(lift.result.object_rise, 0.8 * kLiftHeight);
  const double fb = lift.hold_lifting_force[1], fc = lift.hold_lifting_force[2];
  EXPECT_GT(fb, 0.0);
  EXPECT_GT(fc, 0.0);
  EXPECT_NEAR(fb + fc, lift.mg / 2, 0.15 * lift.mg / 2);
  EXPECT_NEAR(lift.hold_lifting_force[0], lift.mg / 2, 0.15 * lift.mg / 2);
  EXPECT_LT(lift.result.object_tilt * 180 / M_PI, 2.0);
  // The torque condition holds at the CoM for every class (Sec. III-B-2), so the paper's method
  // can stop its search there.
  EXPECT_GE(lift.rho_bc, kDelta);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, TableIObject, ::testing::ValuesIn(TableIObjectNames()),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

}  // namespace
}  // namespace liftgym::tactile
