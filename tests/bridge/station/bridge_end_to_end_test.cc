// The acceptance test of the bridge: the tactile agent, unchanged, against liftgym_bridge's
// service (a real server socket) on a HardwareCell that speaks RTDE, Modbus TCP and the OptoForce
// UDP protocol to the digital twin's emulators, finds the same lambda_x as against the simulator
// directly, within the bisection's resolution (L / 2^6).
//
// What it took (each from a failing run of this test): the bridge reads the DAQs' whole 1 kHz
// streams, the mean per control cycle and the peak for guarded stops (a dome nudging the light
// object reads in single samples a per-cycle reading misses); the twin's servoj moves at the
// cycle's rate instead of jumping; the slide presses by its proportional law (a fixed-speed
// press overshoots by speed x one cycle's latency); the agent re-measures the fast first probe's
// contact slowly; and a grasp on a gripper that moves in position counts settles at or above its
// force (one count is several newtons through a dome: a grasp that settled at 2.6 N for a 5 N
// target read rho_BC = 0.96 at the centre, 36 mm off the CoM, where the simulation reads -0.7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "liftgym/bridge/cell/hardware_cell.h"
#include "liftgym/bridge/station/hardware_station.h"
#include "liftgym/bridge/twin/digital_twin.h"
#include "support/test_server.h"
#include "tactile/results.h"

namespace liftgym::bridge {
namespace {

// Seed 3 in CI; LIFTGYM_E2E_SEED and LIFTGYM_E2E_OBJECT run other cases by hand.
std::uint64_t Seed() {
  const char* s = std::getenv("LIFTGYM_E2E_SEED");
  return s ? std::strtoull(s, nullptr, 10) : 3;
}
std::string Object() {
  const char* o = std::getenv("LIFTGYM_E2E_OBJECT");
  return o ? o : "object01";
}

cell::CellConfig ConfigFor(const twin::DigitalTwin& twin, const std::string& log_path) {
  cell::CellConfig c = cell::LoadCellConfig(LIFTGYM_CELL_EXAMPLE_CONFIG);
  const twin::TwinPorts ports = twin.ports();
  c.log_path = log_path;
  // Between the agent's steps the keepalive takes over after the step watchdog; it must do so
  // well inside the robot-side watchdog's 100 ms of simulated time.
  c.safety.step_watchdog_s = 0.025;
  // The motion primitives plan at the UR10's published joint speeds, as the simulation's motors
  // allow; the bridge's default (half of them) makes the arm lag its path and sweep the fingers
  // through the object (seen: object01 pushed 8 cm and turned 0.33 rad).
  c.safety.joint_speed_fraction = 1.0;
  c.robot.host = "127.0.0.1";
  c.robot.rtde_port = ports.rtde;
  c.robot.dashboard_port = ports.dashboard;
  c.robot.play_program_on_connect = true;
  // The simulated env reads its DAQs unfiltered (sensor_filter_hz 0); so does this cell.
  c.optoforce.filter_hz = 0.0;
  c.gripper.host = "127.0.0.1";
  c.gripper.port = ports.modbus;
  for (std::size_t k = 0; k < 3; ++k) {
    c.optoforce.sensors[k].host = "127.0.0.1";
    c.optoforce.sensors[k].port = ports.optoforce[k];
  }
  cell::ValidateCellConfig(c, "end-to-end test config");
  return c;
}

TEST(BridgeEndToEnd, TheAgentFindsTheSameLambdaThroughTheBridgeAsInSimulation) {
  // The simulator directly (in-process), bisection, object 1.
  agents::TrialSpec sim;
  sim.endpoint = "local";
  sim.object = Object();
  sim.seed = Seed();
  sim.strategies = {agents::Strategy::kBisection};
  const agents::TrialResult direct = agents::RunTrial(sim);
  ASSERT_TRUE(direct.error.empty()) << direct.error;
  ASSERT_EQ(direct.runs.size(), 1u);

  // The same object on the twin, through the device protocols and the bridge.
  twin::DigitalTwinOptions twin_options;
  twin_options.object = Object();
  twin_options.seed = Seed();
  // 100 ms of simulated time without an input package trips the robot-side watchdog; the twin
  // runs in real time so that the bridge has the real robot's margins on a loaded machine.
  twin_options.time_scale = 1.0;
  twin::DigitalTwin twin(twin_options);
  char log_path[] = "/tmp/liftgym-e2e-log-XXXXXX";
  const int fd = mkstemp(log_path);
  ASSERT_GE(fd, 0);
  close(fd);
  cell::HardwareCell hardware(ConfigFor(twin, log_path));
  hardware.Connect();
  // The operator: whenever the bridge asks for the object, it is (already) on the table.
  station::OperatorDesk* desk_ptr = nullptr;
  station::OperatorDesk desk([&](const std::string&) { desk_ptr->Confirm("test operator"); });
  desk_ptr = &desk;
  Registry registry;
  station::RegisterHardwareTactileEnvs(registry, hardware, desk);
  server::ServerOptions server_options;
  server_options.service.registry = &registry;
  server_options.service.backend = "hardware";
  server_options.remote_requires_curve = true;
  testing::TestServer server(server_options);

  const twin::TwinTruth before = twin.Truth();
  std::printf("twin before: object %.4f %.4f theta %.4f, palm %.3f %.3f %.3f\n", before.object_position.x(),
              before.object_position.y(), before.object_theta, before.palm_pose.translation().x(),
              before.palm_pose.translation().y(), before.palm_pose.translation().z());
  agents::TrialSpec real = sim;
  real.endpoint = server.endpoint();
  real.operator_wait = std::chrono::seconds(30);
  const agents::TrialResult bridged = agents::RunTrial(real);
  {
    const twin::TwinTruth after = twin.Truth();
    std::printf("twin after: object %.4f %.4f theta %.4f (moved %.1f mm)\n", after.object_position.x(),
                after.object_position.y(), after.object_theta,
                (after.object_position - before.object_position).head<2>().norm() * 1e3);
  }
  ASSERT_TRUE(bridged.error.empty()) << bridged.error;
  ASSERT_EQ(bridged.runs.size(), 1u);
  const agents::StrategyRun& b = bridged.runs[0];
  const agents::StrategyRun& d = direct.runs[0];
  std::printf("direct: %d probes, %d slides, %d moves, %.1f s sim; bridge: %d probes, %d slides, %d moves, %.1f s sim\n",
              d.exploration.probes, d.exploration.slides, d.exploration.moves, d.sim_s, b.exploration.probes,
              b.exploration.slides, b.exploration.moves, b.sim_s);
  for (const std::string& note : b.exploration.notes) std::printf("  bridge exploration: %s\n", note.c_str());
  // Where the slides left the faces (what the length comes from), both ways.
  for (const auto* run : {&d, &b}) {
    std::printf("  %s end separate points:", run == &d ? "direct" : "bridge");
    for (const agents::Point3& p : run->exploration.points.end_separate_points) std::printf(" (%.4f %.4f)", p.x, p.y);
    std::printf("\n");
  }
  for (const agents::LiftRecord& l : b.search.lifts) {
    std::printf("  bridge lift at %+.1f mm, %.1f N: outcome %d, held %d, rho_bc %.2f, hold %.2f %.2f %.2f\n",
                l.position * 1e3, l.grasp_force, l.outcome, l.Held(), l.rho_bc.value_or(NAN), l.hold_force[0],
                l.hold_force[1], l.hold_force[2]);
  }
  ASSERT_TRUE(b.exploration.estimate.valid) << b.exploration.estimate.failure;
  EXPECT_FALSE(bridged.truth.available) << "the bridge must not report simulator truth";

  // Score the bridged run against the twin's truth, as Score does against the simulator's.
  const twin::TwinTruth truth = twin.Truth();
  const double length = direct.truth.length;
  const double bound = length / 64.0;
  const agents::CuboidEstimate& g = b.exploration.estimate;
  const agents::Point3 p = g.AlongAxis(b.search.com_position);
  const double along = (p.x - truth.object_position.x()) * std::cos(truth.object_theta) +
                       (p.y - truth.object_position.y()) * std::sin(truth.object_theta);
  std::printf("direct: lambda_x %.3f, %d lifts; bridge: lambda_x %.3f, %d lifts, CoM error %.1f mm (bound %.1f)\n",
              d.search.lambda_x, d.search.LiftCount(), b.search.lambda_x, b.search.LiftCount(),
              std::abs(along - truth.com_object.x()) * 1e3, bound * 1e3);
  EXPECT_NEAR(g.length, length, 0.004) << "object length through the bridge";
  EXPECT_LE(std::abs(along - truth.com_object.x()), bound) << "CoM along the axis through the bridge";
  EXPECT_NEAR(b.search.lambda_x, d.search.lambda_x,
              std::abs(agents::ComFeatureLambda(d.search.com_position + bound, length) -
                       agents::ComFeatureLambda(d.search.com_position, length)) + 1e-3);
  hardware.Disconnect();
  std::remove(log_path);
}

}  // namespace
}  // namespace liftgym::bridge

