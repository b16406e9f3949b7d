// tactile_rho_curve: the torque-condition statistic rho_BC along an object's main axis, as in
// Fig. 3 of Yao, Kaboli, Cheng, "Tactile-based Object Center of Mass Exploration and
// Discrimination" (shared/papers/tactile-com-exploration.md, Sec. III-B/C).
//
// The object lies on the table with its main axis along a known direction; the cell lifts it
// by dh = 30 mm in pinch mode at N evenly spaced positions along that axis, one fresh cell per
// position, and reports for each lift rho_BC = Pearson(f_B, f_C) over the lifting forces that
// fingers B and C recorded during lift and hold, next to the mean hold forces and what the
// object did (rise, tilt). Runs in-process on the env layer (liftgym::env), not through a server:
// it measures the simulated cell itself.
//
//   tactile_rho_curve --object object01 --positions 21 --out-csv rho.csv --out-png rho.png
//
// Positions are along the object's x axis (object frame: origin at the geometric centre); B
// sits at palm +y, which Primitives::PalmDown turns along +axis, so B is the finger on the +x
// side of the grasp and C the one on the -x side.

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "liftgym/env/errors.h"
#include "liftgym/env/rng.h"
#include "tactile/object_body.h"
#include "tactile/object_description.h"
#include "tactile/optoforce_sensor.h"
#include "tactile/primitives.h"
#include "tactile/signal_stats.h"
#include "tactile/tactile_cell.h"

extern char** environ;

namespace {

using namespace liftgym;
using namespace liftgym::tactile;

constexpr double kGravity = 9.81;
constexpr double kDelta = 0.9;  // the paper's rho threshold (Sec. III-B-2)
// Where the object's geometric centre lies on the table (m): well inside the UR10's reach with
// the palm pointing down, as in tactile_cell_test.
constexpr double kObjectX = 0.75, kObjectY = 0.0;
// The default grasp force is this multiple of the closed-form minimum m g / (2 mu): the paper
// raises the force until no linear slip occurs; a fixed margin gives every position the same
// force, so rho alone changes along the axis.
constexpr double kGraspForceMargin = 2.0;
// Finger closing speed (m/s): the primitive's own default unless --close-speed is given.
const double kDefaultCloseSpeed = LiftRequest{}.close_speed;

struct Options {
  std::string object_name;
  std::string object_file;
  int positions = 21;
  std::optional<double> from, to;         // m from the geometric centre
  std::optional<double> grasp_force;      // N at finger A
  double axis_deg = 0.0;                  // main-axis direction on the table, from world +x
  double close_speed = kDefaultCloseSpeed;  // m/s
  std::string out_csv;
  std::string out_png;
  std::string python = "/usr/bin/python3";
  std::string plot_script;
  std::uint64_t seed = 0;
  int threads = 2;
};

void Usage() {
  std::printf(
      "usage: tactile_rho_curve (--object NAME | --object-file PATH) [--positions N]\n"
      "                         [--from M --to M] [--grasp-force N] [--axis-deg DEG]\n"
      "                         [--out-csv PATH] [--out-png PATH] [--seed S] [--threads T]\n"
      "                         [--close-speed M/S] [--python PATH] [--plot-script PATH]\n"
      "Lifts the object 30 mm at N evenly spaced positions along its main axis and prints\n"
      "rho_BC, the Pearson correlation of fingers B and C's lifting forces (paper Fig. 3).\n"
      "  --object NAME      catalogue object (object01 .. object12, tableII_a .. tableII_c)\n"
      "  --object-file PATH object description JSON\n"
      "  --positions N      number of lifting positions (default 21)\n"
      "  --from/--to M      range of positions, metres from the geometric centre along the\n"
      "                     main axis (default: the whole graspable length, where both B and C\n"
      "                     domes stay on the top face's length)\n"
      "  --grasp-force N    normal force at finger A (default 2 x m g / (2 mu))\n"
      "  --axis-deg DEG     direction of the object's main axis on the table (default 0)\n"
      "  --close-speed M/S  fingertip closing speed (default: LiftRequest's, 0.02)\n"
      "  --out-csv PATH     write the curve as CSV\n"
      "  --out-png PATH     plot it (writes the CSV to PATH.csv when --out-csv is not given)\n"
      "  --seed S           seed of the simulated OptoForce sensors (offset, noise), whose\n"
      "                     readings give the rho_bc_sensed column (default 0)\n"
      "  --threads T        lifts run in parallel, one Bullet world each (default 2)\n"
      "  --python PATH      interpreter for the plot (default /usr/bin/python3)\n"
      "  --plot-script PATH plot_rho_curve.py (default: the one next to this tool's source)\n");
}

double ParseDouble(std::string_view flag, const char* text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v)) {
    Fail(ErrorCode::kInvalidArgument, std::string(flag) + ": '" + text + "' is not a number");
  }
  return v;
}

long long ParseInteger(std::string_view flag, const char* text) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0') {
    Fail(ErrorCode::kInvalidArgument, std::string(flag) + ": '" + text + "' is not an integer");
  }
  return v;
}

Options ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      Usage();
      std::exit(0);
    }
    if (i + 1 >= argc) Fail(ErrorCode::kInvalidArgument, std::string(flag) + ": missing value or unknown flag");
    const char* value = argv[++i];
    if (flag == "--object") {
      o.object_name = value;
    } else if (flag == "--object-file") {
      o.object_file = value;
    } else if (flag == "--positions") {
      const long long n = ParseInteger(flag, value);
      if (n < 1 || n > 10000) Fail(ErrorCode::kInvalidArgument, "--positions must be in 1..10000");
      o.positions = static_cast<int>(n);
    } else if (flag == "--from") {
      o.from = ParseDouble(flag, value);
    } else if (flag == "--to") {
      o.to = ParseDouble(flag, value);
    } else if (flag == "--grasp-force") {
      o.grasp_force = ParseDouble(flag, value);
      if (*o.grasp_force <= 0) Fail(ErrorCode::kInvalidArgument, "--grasp-force must be > 0");
    } else if (flag == "--axis-deg") {
      o.axis_deg = ParseDouble(flag, value);
    } else if (flag == "--close-speed") {
      o.close_speed = ParseDouble(flag, value);
      if (o.close_speed <= 0) Fail(ErrorCode::kInvalidArgument, "--close-speed must be > 0");
    } else if (flag == "--out-csv") {
      o.out_csv = value;
    } else if (flag == "--out-png") {
      o.out_png = value;
    } else if (flag == "--seed") {
      const long long s = ParseInteger(flag, value);
      if (s < 0) Fail(ErrorCode::kInvalidArgument, "--seed must be >= 0");
      o.seed = static_cast<std::uint64_t>(s);
    } else if (flag == "--threads") {
      const long long t = ParseInteger(flag, value);
      if (t < 1 || t > 64) Fail(ErrorCode::kInvalidArgument, "--threads must be in 1..64");
      o.threads = static_cast<int>(t);
    } else if (flag == "--python") {
      o.python = value;
    } else if (flag == "--plot-script") {
      o.plot_script = value;
    } else {
      Fail(ErrorCode::kInvalidArgument, "unknown flag " + std::string(flag) + " (see --help)");
    }
  }
  if (o.object_name.empty() == o.object_file.empty()) {
    Fail(ErrorCode::kInvalidArgument, "give exactly one of --object NAME and --object-file PATH");
  }
  if (o.from.has_value() != o.to.has_value()) {
    Fail(ErrorCode::kInvalidArgument, "--from and --to go together");
  }
  return o;
}

/// What one lift at one position gave.
struct PositionResult {
  double position = 0.0;           ///< m along the main axis from the geometric centre
  double position_from_com = 0.0;  ///< m along the main axis from the true CoM
  bool reachable = false;
  bool contact = false;
  std::string failure;
  std::optional<double> rho_bc;         ///< from the simulated contact forces (truth)
  std::optional<double> rho_bc_sensed;  ///< from the simulated OptoForce readings
  std::array<double, 3> hold_lifting_force{};  ///< mean over the hold, N
  std::array<double, 3> hold_normal_force{};   ///< mean over the hold, N
  bool reached_height = false;
  double object_rise = 0.0;  ///< m
  double object_tilt_deg = 0.0;
  std::size_t samples = 0;
};

/// The fixed setup shared by all positions.
struct CurveSetup {
  ObjectDescription object;
  double axis_theta = 0.0;
  double grasp_force = 0.0;
  double close_speed = kDefaultCloseSpeed;
  double com_x = 0.0;  ///< true CoM along the main axis, object frame (m)
  double half_bc = 0.0;  ///< d: half the B-C distance along the axis (m)
  std::uint64_t seed = 0;
};

/// Lifts the object once at `position` in a cell of its own.
PositionResult LiftAt(const CurveSetup& setup, double position, std::size_t index) {
  PositionResult out;
  out.position = position;
  out.position_from_com = position - setup.com_x;

  TactileCell cell;
  const ObjectDescription& object = setup.object;
  const ObjectBody body = AddObjectBody(
      cell.world(), object, PoseOnSurface(object, 0.0, kObjectX, kObjectY, setup.axis_theta));
  const Eigen::Vector2d axis(std::cos(setup.axis_theta), std::sin(setup.axis_theta));
  const Eigen::Vector2d grasp_xy = Eigen::Vector2d(kObjectX, kObjectY) + position * axis;

  // Start with the palm pointing down 0.3 m above the grasp point, B-C line along the axis.
  JointVector home;
  home << 0, -1.2, 1.6, -1.97, -1.57, 0;
  const IkSeededResult start = cell.SolvePalmIk(
      Primitives::PalmDown(grasp_xy, setup.axis_theta, 0.3), home);
  if (!start.ok()) {
    out.failure = "no IK solution above the grasp point";
    return out;
  }
  cell.SetArmJointsNow(*start.q);

  // The OptoForce model sees the same contact forces as the truth columns; each position has
  // its own noise stream (seed, index), so results do not depend on thread scheduling.
  Rng rng(setup.seed * 1000003u + index);
  std::array<OptoForceSensor, 3> sensors;
  for (OptoForceSensor& s : sensors) s.Reset(rng, cell.time_s());
  struct SensedLift {
    double time;
    double lifting;
  };
  std::array<std::vector<SensedLift>, 3> sensed;
  Primitives primitives(cell);
  primitives.set_truth_object(body.body);
  primitives.set_step_observer([&] {
    for (Finger f : kFingers) {
      const auto k = static_cast<std::size_t>(f);
      const Eigen::Matrix3d world_r_sensor = cell.SensorFrame(f).linear();
      sensors[k].Update(cell.time_s(), cell.DomeForceSensor(f));
      for (const OptoForceSample& s : sensors[k].TakeSamples()) {
        sensed[k].push_back({s.time, DecomposeContactForce(s.force, world_r_sensor).lifting});
      }
    }
  });

  LiftRequest request;
  request.grasp_xy = grasp_xy;
  request.axis_theta = setup.axis_theta;
  request.grasp_height = object.size.z() / 2;
  request.half_width = object.size.y() / 2;
  request.grasp_force = setup.grasp_force;
  request.close_speed = setup.close_speed;
  const LiftResult lift = primitives.Lift(request);

  out.reachable = lift.reachable;
  out.contact = lift.contact;
  out.failure = lift.failure;
  out.reached_height = lift.reached_height;
  out.object_rise = lift.object_rise;
  out.object_tilt_deg = lift.object_tilt * 180.0 / M_PI;
  out.hold_normal_force = lift.normal_force;
  const std::vector<ForceSample>& samples = lift.lift_samples;
  out.samples = samples.size();
  if (samples.size() < 2) return out;

  std::vector<double> fb, fc;
  fb.reserve(samples.size());
  fc.reserve(samples.size());
  for (const ForceSample& s : samples) {
    fb.push_back(s.on_object_world[static_cast<std::size_t>(Finger::kB)].z());
    fc.push_back(s.on_object_world[static_cast<std::size_t>(Finger::kC)].z());
  }
  out.rho_bc = PearsonCorrelationIfDefined(fb, fc);

  const auto hold_steps = std::min(
      samples.size(), static_cast<std::size_t>(std::lround(request.hold_s / cell.config().time_step_s)));
  for (std::size_t i = samples.size() - hold_steps; i < samples.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      out.hold_lifting_force[k] += samples[i].on_object_world[k].z() / static_cast<double>(hold_steps);
    }
  }

  // The same statistic from what the sensors read over the same window (lift and hold).
  const double t0 = samples.front().time_s - 1e-9, t1 = samples.back().time_s + 1e-9;
  std::vector<double> sb, sc;
  const auto& b = sensed[static_cast<std::size_t>(Finger::kB)];
  const auto& c = sensed[static_cast<std::size_t>(Finger::kC)];
  for (std::size_t i = 0; i < std::min(b.size(), c.size()); ++i) {
    if (b[i].time < t0 || b[i].time > t1) continue;
    sb.push_back(b[i].lifting);
    sc.push_back(c[i].lifting);
  }
  if (sb.size() >= 2) out.rho_bc_sensed = PearsonCorrelationIfDefined(sb, sc);
  return out;
}

std::string FormatOptional(const std::optional<double>& v, const char* format) {
  if (!v) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

void WriteCsv(const std::filesystem::path& path, const CurveSetup& setup,
              const std::vector<PositionResult>& results) {
  std::ofstream csv(path);
  if (!csv) Fail(ErrorCode::kNotFound, "cannot write " + path.string());
  const ObjectDescription& o = setup.object;
  // '#' lines carry what the plot needs besides the columns (object, CoM, d, mass, delta).
  char meta[512];
  std::snprintf(meta, sizeof meta,
                "# object=%s length_m=%.6f mass_kg=%.6f com_x_m=%.6f half_bc_m=%.6f "
                "grasp_force_n=%.4f close_speed_mps=%.4f friction=%.4f delta=%.2f lift_height_m=0.03 "
                "seed=%llu\n",
                o.name.c_str(), o.size.x(), o.TotalMass(), setup.com_x, setup.half_bc,
                setup.grasp_force, setup.close_speed, o.friction, kDelta,
                static_cast<unsigned long long>(setup.seed));
  csv << meta;
  csv << "position_m,position_from_com_m,rho_bc,rho_bc_sensed,lift_force_a_n,lift_force_b_n,"
         "lift_force_c_n,normal_force_a_n,normal_force_b_n,normal_force_c_n,reached_height,"
         "object_rise_m,object_tilt_deg,contact,failure\n";
  for (const PositionResult& r : results) {
    char line[512];
    std::snprintf(line, sizeof line, "%.6f,%.6f,%s,%s,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%d,%.6f,%.4f,%d,",
                  r.position, r.position_from_com, FormatOptional(r.rho_bc, "%.6f").c_str(),
                  FormatOptional(r.rho_bc_sensed, "%.6f").c_str(), r.hold_lifting_force[0],
                  r.hold_lifting_force[1], r.hold_lifting_force[2], r.hold_normal_force[0],
                  r.hold_normal_force[1], r.hold_normal_force[2], r.reached_height ? 1 : 0,
                  r.object_rise, r.object_tilt_deg, r.contact ? 1 : 0);
    std::string failure = r.failure;
    std::replace(failure.begin(), failure.end(), ',', ';');
    csv << line << failure << "\n";
  }
  if (!csv) Fail(ErrorCode::kInternal, "writing " + path.string() + " failed");
}

void PrintTable(const CurveSetup& setup, const std::vector<PositionResult>& results) {
  const ObjectDescription& o = setup.object;
  std::printf("%s: %.0f x %.0f x %.0f mm, %.0f g, friction %.2f, CoM at x = %+.2f mm; d = %.1f mm; "
              "grasp force %.2f N (m g / (2 mu) = %.2f N), closing at %.1f mm/s\n",
              o.name.c_str(), o.size.x() * 1e3, o.size.y() * 1e3, o.size.z() * 1e3,
              o.TotalMass() * 1e3, o.friction, setup.com_x * 1e3, setup.half_bc * 1e3,
              setup.grasp_force, o.TotalMass() * kGravity / (2 * o.friction), setup.close_speed * 1e3);
  std::printf("%9s %9s %8s %8s %7s %7s %7s %7s %7s %5s\n", "pos_mm", "from_com", "rho_bc",
              "rho_sens", "fA_N", "fB_N", "fC_N", "rise_mm", "tilt_dg", "lift");
  for (const PositionResult& r : results) {
    std::printf("%+9.1f %+9.1f %8s %8s %7.3f %7.3f %7.3f %7.1f %7.2f %5s%s%s\n", r.position * 1e3,
                r.position_from_com * 1e3, FormatOptional(r.rho_bc, "%.3f").c_str(),
                FormatOptional(r.rho_bc_sensed, "%.3f").c_str(), r.hold_lifting_force[0],
                r.hold_lifting_force[1], r.hold_lifting_force[2], r.object_rise * 1e3,
                r.object_tilt_deg, r.reached_height ? "yes" : "no",
                r.failure.empty() ? "" : "  ", r.failure.c_str());
  }
  const double fsum = o.TotalMass() * kGravity / 2;
  std::printf("statics at the CoM: f_A = f_B + f_C = m g / 2 = %.3f N; f_B - f_C = m g r / d; "
              "rho_BC >= %.1f expected while |r| < d/2 = %.1f mm\n",
              fsum, kDelta, setup.half_bc * 1e3 / 2);
}

// The plot script: given, or compiled in (LIFTGYM_RHO_PLOT_SCRIPT, the source folder's copy),
// or next to the executable.
std::filesystem::path PlotScript(const Options& o, const char* argv0) {
  if (!o.plot_script.empty()) return o.plot_script;
#ifdef LIFTGYM_RHO_PLOT_SCRIPT
  if (std::filesystem::exists(LIFTGYM_RHO_PLOT_SCRIPT)) return LIFTGYM_RHO_PLOT_SCRIPT;
#endif
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) exe = argv0;
  return exe.parent_path() / "plot_rho_curve.py";
}

// Runs the plot script without a shell (no quoting of paths).
void RunPlot(const Options& o, const std::filesystem::path& script, const std::string& csv,
             const std::string& png) {
  std::vector<std::string> args = {o.python, script.string(), csv, png};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, o.python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) Fail(ErrorCode::kNotFound, "cannot run " + o.python + ": " + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) Fail(ErrorCode::kInternal, "waitpid failed");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    Fail(ErrorCode::kInternal, "plot script " + script.string() + " failed");
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = ParseOptions(argc, argv);
    CurveSetup setup;
    setup.object = options.object_file.empty() ? LoadBuiltinObject(options.object_name)
                                               : LoadObjectFile(options.object_file);
    setup.axis_theta = options.axis_deg * M_PI / 180.0;
    setup.com_x = setup.object.CentreOfMass().x();
    setup.seed = options.seed;
    setup.close_speed = options.close_speed;
    const GripperGeometry gripper = TactileCellConfig{}.gripper;
    setup.half_bc = gripper.finger_base_y;  // B and C close in parallel planes at +-y
    const double mu = setup.object.friction * TactileCellConfig{}.dome.friction;
    setup.grasp_force = options.grasp_force.value_or(
        kGraspForceMargin * setup.object.TotalMass() * kGravity / (2 * mu));

    // Graspable length: both domes (at +-d around the grasp point) fully over the object.
    const double reach = setup.object.size.x() / 2 - setup.half_bc - gripper.dome_radius;
    if (reach <= 0 && !options.from) {
      Fail(ErrorCode::kInvalidArgument, "object too short for the B-C span of the pinch");
    }
    const double from = options.from.value_or(-reach), to = options.to.value_or(reach);
    std::vector<double> positions;
    for (int i = 0; i < options.positions; ++i) {
      positions.push_back(options.positions == 1
                              ? 0.5 * (from + to)
                              : from + (to - from) * i / (options.positions - 1));
    }

    std::vector<PositionResult> results(positions.size());
    std::atomic<std::size_t> next{0};
    std::mutex error_mutex;
    std::exception_ptr error;
    auto worker = [&] {
      for (std::size_t i = next++; i < positions.size(); i = next++) {
        try {
          results[i] = LiftAt(setup, positions[i], i);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    const int threads = std::min<int>(options.threads, static_cast<int>(positions.size()));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);

    PrintTable(setup, results);
    std::string csv = options.out_csv;
    if (csv.empty() && !options.out_png.empty()) csv = options.out_png + ".csv";
    if (!csv.empty()) {
      WriteCsv(csv, setup, results);
      std::printf("wrote %s\n", csv.c_str());
    }
    if (!options.out_png.empty()) {
      RunPlot(options, PlotScript(options, argv[0]), csv, options.out_png);
      std::printf("wrote %s\n", options.out_png.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tactile_rho_curve: %s\n", e.what());
    return 2;
  }
}
