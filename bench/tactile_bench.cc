// Real-time factor (simulated seconds per wall second) of the Bullet tactile cell:
//   BM_RawStep       one physics step of the cell with object 1 resting on the table and the
//                    gripper open above it (no contacts with the fingers): the floor cost of
//                    the UR10 + Robotiq multibody and the object.
//   BM_LiftPrimitive one complete Primitives::Lift on object 1 at its CoM (approach, close,
//                    settle, lift 30 mm, hold, set down, release, retreat), settings of
//                    agents/tactile_rho_curve; threads:2 runs two independent cells at once
//                    (the rho tool's parallelism), its rtf summed over both.
// The "rtf" counter is simulated time over wall time measured around the simulated work only
// (cell construction and IK are outside it). Not a test: run bench/tactile_bench by hand.
#include <benchmark/benchmark.h>

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tactile/object_body.h"
#include "tactile/object_description.h"
#include "tactile/primitives.h"
#include "tactile/tactile_cell.h"

namespace {

using namespace liftgym;
using namespace liftgym::tactile;
using Clock = std::chrono::steady_clock;

constexpr double kCentreX = 0.75;

// CPU time of the calling thread (s): with the 2 cores shared, wall-clock RTF also measures the
// neighbours' load; the CPU-time RTF ("rtf_cpu") is what the simulation itself costs.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// A cell with object 1 on the table and the palm 0.3 m above its CoM, fingers open.
struct Object1Cell {
  TactileCell cell;
  ObjectDescription object = LoadBuiltinObject("object01");
  ObjectBody body;
  Eigen::Vector2d grasp_xy;

  Object1Cell() {
    body = AddObjectBody(cell.world(), object, PoseOnSurface(object, 0.0, kCentreX, 0.0, 0.0));
    grasp_xy = Eigen::Vector2d(kCentreX + object.CentreOfMass().x(), 0.0);
    JointVector home;
    home << 0, -1.2, 1.6, -1.97, -1.57, 0;
    const IkSeededResult start =
        cell.kinematics().SolveIkClosestToSeed(Primitives::PalmDown(grasp_xy, 0.0, 0.3), home);
    if (start.ok()) cell.SetArmJointsNow(*start.q);
    for (Finger f : kFingers) {
      cell.SetFingerTarget(f, cell.PinchAngleForGap(f, object.size.y() / 2 + 0.012), 15.0);
    }
  }
};

void BM_RawStep(benchmark::State& state) {
  Object1Cell setup;
  for (int i = 0; i < 200; ++i) setup.cell.Step();  // let the object settle on the table
  const double sim_start = setup.cell.time_s();
  const double cpu_start = ThreadCpuSeconds();
  const auto wall_start = Clock::now();
  for (auto _ : state) setup.cell.Step();
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const double cpu = ThreadCpuSeconds() - cpu_start;
  const double sim = setup.cell.time_s() - sim_start;
  state.counters["rtf"] = sim / wall;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["step_us"] = 1e6 * wall / static_cast<double>(state.iterations());
}

void BM_LiftPrimitive(benchmark::State& state) {
  double sim = 0.0, wall = 0.0, cpu = 0.0;
  bool lifted = true;
  for (auto _ : state) {
    state.PauseTiming();
    auto setup = std::make_unique<Object1Cell>();
    Primitives primitives(setup->cell);
    primitives.set_truth_object(setup->body.body);
    LiftRequest request;
    request.grasp_xy = setup->grasp_xy;
    request.grasp_height = setup->object.size.z() / 2;
    request.half_width = setup->object.size.y() / 2;
    request.grasp_force = 2.0 * setup->object.TotalMass() * 9.81 / (2 * setup->object.friction);
    const double sim_start = setup->cell.time_s();
    state.ResumeTiming();

    const double cpu_start = ThreadCpuSeconds();
    const auto wall_start = Clock::now();
    const LiftResult result = primitives.Lift(request);
    wall += std::chrono::duration<double>(Clock::now() - wall_start).count();
    cpu += ThreadCpuSeconds() - cpu_start;
    sim += setup->cell.time_s() - sim_start;
    lifted = lifted && result.reached_height;

    state.PauseTiming();
    setup.reset();
    state.ResumeTiming();
  }
  // Summed over threads: the aggregate RTF of the cells running side by side.
  state.counters["rtf"] = sim / wall;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["sim_s"] = benchmark::Counter(sim / static_cast<double>(state.iterations()),
                                               benchmark::Counter::kAvgThreads);
  if (!lifted) state.SkipWithError("object 1 did not reach the lift height");
}

BENCHMARK(BM_RawStep)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_LiftPrimitive)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0)
    ->Threads(1)->Threads(2);

// Console output as usual, plus the rtf of every run for the closing summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  SummaryReporter()
      : ConsoleReporter(isatty(fileno(stdout)) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      const auto rtf = run.counters.find("rtf");
      const auto rtf_cpu = run.counters.find("rtf_cpu");
      if (rtf != run.counters.end() && rtf_cpu != run.counters.end()) {
        rtf_[run.benchmark_name()] = {rtf->second.value, rtf_cpu->second.value};
      }
    }
  }
  /// Per run name: (rtf on wall time, rtf on thread CPU time).
  const std::map<std::string, std::pair<double, double>>& rtf() const { return rtf_; }

 private:
  std::map<std::string, std::pair<double, double>> rtf_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stderr);
  std::printf("\nTactile cell real-time factor, simulated s per second (dt = 1 ms; threads:2 is the\n"
              "sum over two cells):\n  %-52s %8s %8s\n", "run", "wall", "cpu");
  for (const auto& [name, rtf] : reporter.rtf()) {
    std::printf("  %-52s %8.2f %8.2f\n", name.c_str(), rtf.first, rtf.second);
  }
  return 0;
}
