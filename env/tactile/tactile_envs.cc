// The tactile cell's envs: TactileCell-v0 (low-level: palm velocity and finger commands every
// control period) and TactileProbe-v0 (one paper primitive per step). Both rebuild the Bullet
// cell on every reset, place the object from the reset seed, zero the fingertip sensors as the
// real DAQ is zeroed, and report ground truth only under info["ground_truth"].

#include <algorithm>
#include <cmath>
#include <numbers>

#include "liftgym/env/env.h"
#include "liftgym/env/options.h"
#include "liftgym/env/registry.h"
#include "liftgym/env/rng.h"
#include "tactile/exploration.h"
#include "tactile/object_body.h"
#include "tactile/object_description.h"
#include "tactile/optoforce_sensor.h"
#include "tactile/primitives.h"
#include "tactile/signal_stats.h"
#include "tactile/tactile_cell.h"
#include "tactile/tactile_station.h"

namespace liftgym {
namespace tactile {
namespace {

// Where the object may lie (world frame, table top z = 0): its centre within these ranges and
// its main axis at theta (against world +x) within +-kYawRange. The reset seed draws the pose.
using layout::kObjectXMin;
using layout::kObjectXMax;
using layout::kObjectYMin;
using layout::kObjectYMax;
using layout::kYawRange;
// The workspace cuboid the palm and the probes move in.
constexpr double kWorkXMin = 0.40, kWorkXMax = 1.10;
constexpr double kWorkYMin = -0.50, kWorkYMax = 0.50;
constexpr double kWorkZMin = 0.0, kWorkZMax = 0.45;
using layout::kHomeHeight;
constexpr double kPi = std::numbers::pi;

const char kProbeDescription[] =
    "Tactile cell (UR10, Robotiq 3-Finger, OptoForce): one primitive per step (probe, slide, lift)";
const char kCellDescription[] =
    "Tactile cell (UR10, Robotiq 3-Finger, OptoForce): palm velocity and finger commands at 50 Hz";

Value DefaultOptionsImpl() {
  Value o = Value::Dict();
  o.Set("object", Value::Text("object01"));            // a catalogue name (assets/tactile)
  o.Set("object_file", Value::Text(""));               // or a JSON file path
  o.Set("object_description", Value::Dict());          // or an inline description
  o.Set("randomize_pose", Value::Flag(true));          // draw the object's pose from the seed
  o.Set("sensor_rate_hz", Value::Integer(1000));        // OptoForce DAQ rate
  o.Set("sensor_filter_hz", Value::Number(0.0));        // DAQ low-pass, 0 = none
  o.Set("sensor_noise_n", Value::Number(0.005));
  o.Set("sensor_bias_n", Value::Number(0.1));           // removed by the zeroing at reset
  o.Set("solver_iterations", Value::Integer(50));
  return o;
}

Value Vec(const Eigen::VectorXd& v) {
  std::vector<double> xs(v.data(), v.data() + v.size());
  return Value::Of(Tensor::Vector<double>(xs));
}

// The object selected by options: an inline description, a file, or a catalogue name, in that
// order of precedence. Reset options may override any of the three.
ObjectDescription SelectObject(const Value& options, std::string_view context) {
  if (const Value* inline_desc = options.Find("object_description");
      inline_desc && inline_desc->is_dict() && inline_desc->size() > 0) {
    return ObjectFromOption(*inline_desc, std::string(context) + " 'object_description'");
  }
  if (const Value* file = options.Find("object_file"); file && !file->text().empty()) {
    return LoadObjectFile(file->text());
  }
  return ObjectFromOption(options.At("object"), std::string(context) + " 'object'");
}

// The simulation's station: the Bullet cell, the object, the DAQ models, the generator.
class SimStation final : public TactileStation {
 public:
  explicit SimStation(const EnvConfig& config)
      : options_(config.options), rng_(config.seed ? *config.seed : Rng::EntropySeed()) {
    const std::string ctx = config.env_id + " option";
    object_ = SelectObject(options_, ctx);  // fail at make time on a bad object
    sensor_config_.sample_rate_hz = static_cast<int>(OptionInteger(options_, "sensor_rate_hz"));
    sensor_config_.filter_cutoff_hz = OptionNumber(options_, "sensor_filter_hz");
    sensor_config_.noise_std_n = OptionNumber(options_, "sensor_noise_n");
    sensor_config_.bias_std_n = OptionNumber(options_, "sensor_bias_n");
    RequireInRange(ctx, "sensor_noise_n", sensor_config_.noise_std_n, 0.0, 1.0);
    RequireInRange(ctx, "sensor_bias_n", sensor_config_.bias_std_n, 0.0, 5.0);
    OptoForceSensor check(sensor_config_);  // refuses rates and filters the DAQ does not have
    cell_config_.solver_iterations = static_cast<int>(OptionInteger(options_, "solver_iterations"));
    RequireInRange(ctx, "solver_iterations", cell_config_.solver_iterations, 5, 500);
  }

  /// Builds a fresh cell. Reset options: "object", "object_file", "object_description" as the
  /// make options, and "object_pose" (x, y, theta) to place the object instead of drawing it.
  void Reset(std::optional<std::uint64_t> seed, const Value& options) override {
    // Check every option before touching any state.
    for (const auto& key : options.keys()) {
      if (key != "object" && key != "object_file" && key != "object_description" &&
          key != "object_pose") {
        Fail(ErrorCode::kInvalidArgument,
             "reset option '" + key + "' is unknown; known: object, object_file, "
             "object_description, object_pose");
      }
    }
    ObjectDescription object = object_;
    if (options.Contains("object") || options.Contains("object_file") ||
        options.Contains("object_description")) {
      // A reset that names an object replaces the make-time choice entirely.
      Value chosen = Value::Dict();
      chosen.Set("object", options.Find("object") ? *options.Find("object") : options_.At("object"));
      chosen.Set("object_file", options.Find("object_file") ? *options.Find("object_file") : Value::Text(""));
      chosen.Set("object_description", options.Find("object_description")
                                           ? *options.Find("object_description")
                                           : Value::Dict());
      object = SelectObject(chosen, "reset option");
    }
    std::optional<Eigen::Vector3d> pose;
    if (const Value* p = options.Find("object_pose")) {
      if (!p->is_tensor() || p->tensor().shape() != std::vector<std::int64_t>{3} ||
          p->tensor().dtype() == DType::kBool) {
        Fail(ErrorCode::kInvalidArgument,
             "reset option 'object_pose' must be a numeric tensor of shape [3] (x, y, theta), got " +
                 p->DebugString());
      }
      const auto xs = p->tensor().ToDoubles();
      RequireInRange("reset option", "object_pose[0]", xs[0], kObjectXMin, kObjectXMax);
      RequireInRange("reset option", "object_pose[1]", xs[1], kObjectYMin, kObjectYMax);
      RequireInRange("reset option", "object_pose[2]", xs[2], -kYawRange, kYawRange);
      pose = Eigen::Vector3d(xs[0], xs[1], xs[2]);
    }

    if (seed) rng_.Seed(*seed);
    // Always draw, so the generator advances alike whatever is overridden.
    Eigen::Vector3d drawn(rng_.Uniform(kObjectXMin, kObjectXMax), rng_.Uniform(kObjectYMin, kObjectYMax),
                          rng_.Uniform(-kYawRange, kYawRange));
    if (!OptionFlag(options_, "randomize_pose")) drawn = Eigen::Vector3d(0.75, 0.0, 0.0);
    const Eigen::Vector3d place = pose ? *pose : drawn;

    object_ = object;
    primitives_.reset();
    body_.reset();
    cell_ = std::make_unique<TactileCell>(cell_config_);
    body_ = std::make_unique<ObjectBody>(
        AddObjectBody(cell_->world(), object_, PoseOnSurface(object_, 0.0, place.x(), place.y(), place.z())));
    primitives_ = std::make_unique<Primitives>(*cell_);
    primitives_->set_truth_object(body_->body);
    primitives_->set_step_observer([this] { FeedSensors(); });

    // Home: palm down above the object's nominal place, fingers open, at rest.
    JointVector seed_q;
    seed_q << 0, -1.2, 1.6, -1.97, -1.57, 0;
    const auto home = cell_->SolvePalmIk(
        Primitives::PalmDown(Eigen::Vector2d(layout::kHomeX, layout::kHomeY), 0.0, kHomeHeight), seed_q);
    if (!home.ok()) Fail(ErrorCode::kInternal, "home pose unreachable: " + home.reason);
    for (Finger f : kFingers) cell_->SetFingerTarget(f, cell_->PinchAngleForGap(f, 0.04), 15.0);
    cell_->SetArmJointsNow(*home.q);
    for (auto& s : sensors_) {
      s = OptoForceSensor(sensor_config_);
      s.Reset(rng_, cell_->time_s());
    }
    primitives_->Wait(0.2);
    for (auto& s : sensors_) {
      s.TakeSamples();
      s.Zero();  // the DAQ's bias command, with nothing touching the domes
    }
  }

  void FeedSensors() {
    for (Finger f : kFingers) {
      sensors_[static_cast<std::size_t>(f)].Update(cell_->time_s(), cell_->DomeForceSensor(f));
    }
  }

  /// Sensor samples since the last call, per finger.
  std::array<std::vector<OptoForceSample>, 3> TakeSamples() override {
    std::array<std::vector<OptoForceSample>, 3> out;
    for (std::size_t k = 0; k < 3; ++k) out[k] = sensors_[k].TakeSamples();
    return out;
  }

  std::array<std::optional<OptoForceSample>, 3> LatestSamples() const override {
    std::array<std::optional<OptoForceSample>, 3> out;
    for (std::size_t k = 0; k < 3; ++k) out[k] = sensors_[k].LatestSample();
    return out;
  }

  static Space ObservationSpace(std::vector<std::pair<std::string, Space>> extra = {}) {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<std::pair<std::string, Space>> entries = {
        // Fingertip sensor readings A, B, C (rows) in their sensor frames (N): x along the
        // finger, z the normal (grasping) force, positive when pressing. 40 N range.
        {"forces", Space::Box(DType::kFloat32, {3, 3}, -40.0, 40.0)},
        // Palm (flange) position (m) and orientation quaternion (w, x, y, z), world frame.
        {"palm_pose", Space::Box(DType::kFloat64, {7}, {-2, -2, -2, -1, -1, -1, -1}, {2, 2, 2, 1, 1, 1, 1})},
        // Proximal joint angles of fingers A, B, C (rad, 0 = straight, positive closes).
        {"finger_angles", Space::Box(DType::kFloat64, {3}, -inf, inf)},
    };
    for (auto& e : extra) entries.push_back(std::move(e));
    return Space::Dict(std::move(entries));
  }

  Value GroundTruth() const override {
    Value gt = Value::Dict();
    gt.Set("object_name", Value::Text(object_.name));
    const btTransform pose = body_->ObjectPose();
    const btVector3 o = pose.getOrigin();
    const btVector3 axis = pose.getBasis().getColumn(0);
    Eigen::VectorXd p(4);
    p << o.x(), o.y(), o.z(), std::atan2(axis.y(), axis.x());
    gt.Set("object_pose", Vec(p));  // geometric centre (m) and main-axis angle theta (rad)
    const btVector3 com = body_->CentreOfMassWorld();
    gt.Set("com_world", Vec(Eigen::Vector3d(com.x(), com.y(), com.z())));
    gt.Set("com_object", Vec(object_.CentreOfMass()));  // from the geometric centre, object axes
    gt.Set("lambda", Vec(object_.ComFeature()));
    gt.Set("size", Vec(object_.size));
    gt.Set("mass", Value::Number(object_.TotalMass()));
    return gt;
  }

  static void FillMetadata(EnvSpec& spec) {
    Value m = Value::Dict();
    m.Set("object_x_range_m", Vec(Eigen::Vector2d(kObjectXMin, kObjectXMax)));
    m.Set("object_y_range_m", Vec(Eigen::Vector2d(kObjectYMin, kObjectYMax)));
    m.Set("object_theta_range_rad", Vec(Eigen::Vector2d(-kYawRange, kYawRange)));
    Eigen::VectorXd work(6);
    work << kWorkXMin, kWorkYMin, kWorkZMin, kWorkXMax, kWorkYMax, kWorkZMax;
    m.Set("workspace_min_max_m", Vec(work));
    m.Set("table_height_m", Value::Number(0.0));
    m.Set("fingers", Value::Text("A alone on the palm's +x side; B (+y) and C (-y) opposite"));
    m.Set("ground_truth_key", Value::Text("info['ground_truth']"));
    spec.metadata = m;
  }

  CellHardware& cell() override { return *cell_; }
  Primitives& primitives() override { return *primitives_; }
  const ObjectDescription& object() const { return object_; }
  const OptoForceConfig& sensor_config() const { return sensor_config_; }
  Rng& rng() { return rng_; }

 private:
  Value options_;
  Rng rng_;
  ObjectDescription object_;
  OptoForceConfig sensor_config_;
  TactileCellConfig cell_config_;
  std::unique_ptr<TactileCell> cell_;
  std::unique_ptr<ObjectBody> body_;
  std::unique_ptr<Primitives> primitives_;
  std::array<OptoForceSensor, 3> sensors_;
};

// The observation both envs start from: the newest fingertip readings, palm pose, finger angles.
Value StationObservation(TactileStation& station) {
  Value obs = Value::Dict();
  Tensor forces(DType::kFloat32, {3, 3});
  auto f = forces.mutable_values<float>();
  const auto latest_samples = station.LatestSamples();
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& latest = latest_samples[k];
    for (std::size_t j = 0; j < 3; ++j) {
      f[3 * k + j] = latest ? static_cast<float>(latest->force[static_cast<Eigen::Index>(j)]) : 0.0f;
    }
  }
  obs.Set("forces", Value::Of(std::move(forces)));
  const Eigen::Isometry3d palm = station.cell().PalmPose();
  const Eigen::Quaterniond q(palm.linear());
  Eigen::VectorXd pose(7);
  pose << palm.translation(), q.w(), q.x(), q.y(), q.z();
  obs.Set("palm_pose", Vec(pose));
  Eigen::VectorXd angles(3);
  for (Finger fi : kFingers) angles[static_cast<int>(fi)] = station.cell().FingerAngle(fi);
  obs.Set("finger_angles", Vec(angles));
  return obs;
}

// --- TactileProbe-v0 -------------------------------------------------------------------------

enum class Primitive : std::int64_t { kProbe = 0, kSlide = 1, kLift = 2 };
enum class Outcome : std::int64_t { kDone = 0, kNoContact = 1, kUnreachable = 2, kSlipped = 3 };

class TactileProbeEnv final : public Env {
 public:
  TactileProbeEnv(const EnvConfig& config, std::unique_ptr<TactileStation> station)
      : station_(std::move(station)) {
    spec_.env_id = config.env_id;
    spec_.description = kProbeDescription;
    spec_.observation_space = SimStation::ObservationSpace({
        // Outcome of the last primitive: 0 done, 1 no contact, 2 unreachable, 3 slip detected.
        {"outcome", Space::Discrete(4)},
        // The last probe's contact point or the last slide's separate point (world, m; zeros
        // before any): the exploratory sensor's vertex there.
        {"point", Space::Box(DType::kFloat64, {3}, -2.0, 2.0)},
    });
    spec_.action_space = Space::Dict({
        // 0 probe, 1 slide, 2 lift; only the chosen primitive's parameters are read.
        {"primitive", Space::Discrete(3)},
        // probe: start xyz of the exploratory sensor's vertex (m), direction xyz (normalised
        // here), maximum travel to the target plane (m), speed (m/s)
        {"probe", Space::Box(DType::kFloat64, {8},
                             {kWorkXMin, kWorkYMin, kWorkZMin, -1, -1, -1, 0.0, 0.005},
                             {kWorkXMax, kWorkYMax, kWorkZMax, 1, 1, 1, 0.3, 0.1})},
        // slide, from the last probe's contact: direction xyz, maximum travel (m), speed (m/s)
        {"slide", Space::Box(DType::kFloat64, {5}, {-1, -1, -1, 0.0, 0.005}, {1, 1, 1, 0.3, 0.1})},
        // grasp x, y (m), axis theta (rad), grasp height (m), half width (m), grasp force (N at
        // finger A), lift height dh (m)
        {"lift", Space::Box(DType::kFloat64, {7},
                            {kWorkXMin, kWorkYMin, -kPi / 2, 0.005, 0.005, 0.5, 0.005},
                            {kWorkXMax, kWorkYMax, kPi / 2, 0.2, 0.05, 30.0, 0.06})},
    });
    // A primitive takes as long as it takes (info["primitive_duration_s"]); the control period
    // given is the physics step the primitives run at.
    spec_.control_period_s = 1e-3;
    spec_.physics_substeps = 1;
    spec_.reward_min = 0.0;
    spec_.reward_max = 0.0;
    spec_.options = config.options;
    SimStation::FillMetadata(spec_);
    spec_.metadata.Set("conformance_steps", Value::Integer(3));  // each step is seconds of physics
    spec_.metadata.Set("variable_step_duration", Value::Flag(true));
  }

  const EnvSpec& spec() const override { return spec_; }

  ResetResult Reset(std::optional<std::uint64_t> seed, const Value& options) override {
    scene_.Reset(seed, options);
    scene_.TakeSamples();
    point_ = Eigen::Vector3d::Zero();
    press_direction_.reset();
    ResetResult r;
    r.observation = Observation(Outcome::kDone);
    r.info.Set("ground_truth", scene_.GroundTruth());
    r.info.Set("sim_time", Value::Number(scene_.cell().time_s()));
    return r;
  }

  StepResult Step(const Value& action) override {
    const auto primitive = static_cast<Primitive>(action.At("primitive").integer());
    StepResult r;
    Value lift_truth;  // what the lift did to the object, reported with the ground truth
    Outcome outcome = Outcome::kDone;
    const double start = scene_.cell().time_s();
    switch (primitive) {
      case Primitive::kLift:
        outcome = RunLift(action.At("lift").tensor().ToDoubles(), r.info, lift_truth);
        break;
      case Primitive::kProbe: outcome = RunProbe(action.At("probe").tensor().ToDoubles(), r.info); break;
      case Primitive::kSlide: outcome = RunSlide(action.At("slide").tensor().ToDoubles(), r.info); break;
    }
    r.observation = Observation(outcome);
    Value truth = scene_.GroundTruth();
    if (lift_truth.is_dict()) truth.Set("lift", std::move(lift_truth));
    r.info.Set("ground_truth", std::move(truth));
    r.info.Set("sim_time", Value::Number(scene_.cell().time_s()));
    r.info.Set("primitive_duration_s", Value::Number(scene_.cell().time_s() - start));
    return r;
  }

 private:
  Value Observation(Outcome outcome) const {
    Value obs = StationObservation(scene_);
    obs.Set("outcome", Value::Integer(static_cast<std::int64_t>(outcome)));
    obs.Set("point", Vec(point_));
    return obs;
  }

  static Eigen::Vector3d Direction(const std::vector<double>& a, std::size_t first, const char* what) {
    const Eigen::Vector3d d(a[first], a[first + 1], a[first + 2]);
    if (d.norm() < 1e-6) {
      Fail(ErrorCode::kInvalidArgument, std::string("action.") + what +
                                            ": the direction (elements " + std::to_string(first) +
                                            ".." + std::to_string(first + 2) + ") must not be zero");
    }
    return d.normalized();
  }

  // The exploratory sensor's stream over a guarded move, at the sensor rate.
  Value SensorStream(double t0) {
    const auto samples = scene_.TakeSamples()[0];
    std::vector<double> times;
    std::vector<float> forces;
    for (const OptoForceSample& s : samples) {
      if (s.time < t0 - 1e-9) continue;
      times.push_back(s.time);
      for (int j = 0; j < 3; ++j) forces.push_back(static_cast<float>(s.force[j]));
    }
    Value stream = Value::Dict();
    stream.Set("time", Value::Of(Tensor::Vector<double>(times)));
    stream.Set("force_a", Value::Of(Tensor::FromValues<float>({static_cast<std::int64_t>(times.size()), 3}, forces)));
    return stream;
  }

  Outcome RunProbe(const std::vector<double>& a, Value& info) {
    ProbeRequest req;
    req.start = Eigen::Vector3d(a[0], a[1], a[2]);
    req.direction = Direction(a, 3, "probe");
    req.max_travel = a[6];
    req.speed = a[7];
    CellHardware& cell = scene_.cell();
    scene_.TakeSamples();
    const ProbeResult result = Probe(cell, scene_.primitives(), req);
    const double t0 = result.samples.empty() ? cell.time_s() : result.samples.front().time_s;
    Value probe = SensorStream(t0);
    probe.Set("contact", Value::Flag(result.contact));
    probe.Set("travel", Value::Number(result.travel));
    if (!result.reachable) {
      probe.Set("failure", Value::Text(result.failure));
      info.Set("probe", probe);
      press_direction_.reset();
      return Outcome::kUnreachable;
    }
    info.Set("probe", probe);
    if (!result.contact) {
      press_direction_.reset();
      return Outcome::kNoContact;
    }
    point_ = result.contact_point;
    press_direction_ = req.direction;
    return Outcome::kDone;
  }

  Outcome RunSlide(const std::vector<double>& a, Value& info) {
    Value slide = Value::Dict();
    if (!press_direction_) {
      slide.Set("failure", Value::Text("slide needs a contact: probe first"));
      info.Set("slide", slide);
      return Outcome::kNoContact;
    }
    SlideRequest req;
    req.direction = Direction(a, 0, "slide");
    req.press_direction = *press_direction_;
    req.max_travel = a[3];
    req.speed = a[4];
    CellHardware& cell = scene_.cell();
    scene_.TakeSamples();
    const SlideResult result = Slide(cell, scene_.primitives(), req);
    const double t0 = result.samples.empty() ? cell.time_s() : result.samples.front().time_s;
    slide = SensorStream(t0);
    slide.Set("separated", Value::Flag(result.separated));
    slide.Set("travel", Value::Number(result.travel));
    press_direction_.reset();  // after a slide the finger is off the face
    if (!result.reachable) {
      slide.Set("failure", Value::Text(result.failure));
      info.Set("slide", slide);
      return Outcome::kUnreachable;
    }
    info.Set("slide", slide);
    if (!result.started || !result.separated) return Outcome::kNoContact;
    point_ = result.separate_point;
    return Outcome::kDone;
  }

  // Runs the lift and records the sensors over the lift and hold, at the sensor rate.
  Outcome RunLift(const std::vector<double>& a, Value& info, Value& truth) {
    LiftRequest req;
    req.grasp_xy = Eigen::Vector2d(a[0], a[1]);
    req.axis_theta = a[2];
    req.grasp_height = a[3];
    req.half_width = a[4];
    req.grasp_force = a[5];
    req.lift_height = a[6];
    scene_.TakeSamples();
    // Keep only the samples of the lift window: the result's own per-step record tells when it
    // started and ended.
    const LiftResult result = scene_.primitives().Lift(req);
    const auto samples = scene_.TakeSamples();
    Value lift = Value::Dict();
    lift.Set("contact", Value::Flag(result.contact));
    if (!result.reachable) {
      lift.Set("failure", Value::Text(result.failure));
      info.Set("lift", lift);
      return Outcome::kUnreachable;
    }
    const double t0 = result.lift_samples.empty() ? 0.0 : result.lift_samples.front().time_s;
    const double t1 = result.lift_samples.empty() ? 0.0 : result.lift_samples.back().time_s;
    // The sensor orientation during the lift: the palm only translates, so the frame of the
    // first lift step holds throughout.
    std::array<Eigen::Matrix3d, 3> rotation;
    for (Finger f : kFingers) rotation[static_cast<std::size_t>(f)] = scene_.cell().SensorFrame(f).linear();
    std::vector<double> times;
    std::array<std::vector<double>, 3> lifting, normal;
    std::array<std::vector<float>, 3> raw;
    // Lift-off makes a loaded contact ring (the object settles on the domes' shear springs):
    // a slip must shed more than 4% of the load per 10 ms to count.
    LinearSlipConfig slip_config;
    slip_config.relative_drop_rate_per_s = 4.0;
    // The timeline is finger A's samples in the lift window, strictly increasing in time; B and C
    // are read at each of those instants (their latest sample then). The simulated DAQs sample
    // together, so this is their own stream; three real DAQs each keep their own clock and
    // may drop different packets.
    for (const OptoForceSample& s : samples[0]) {
      if (s.time < t0 - 1e-9 || s.time > t1 + 1e-9) continue;
      if (!times.empty() && s.time <= times.back()) continue;
      times.push_back(s.time);
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const std::vector<OptoForceSample>& stream = samples[k];
      std::size_t next = 0;  // first sample after the current instant
      for (const double t : times) {
        while (next < stream.size() && stream[next].time <= t + 1e-9) ++next;
        const Eigen::Vector3d force = next > 0 ? stream[next - 1].force
                                    : stream.empty() ? Eigen::Vector3d::Zero()
                                                     : stream.front().force;
        const ContactForceDecomposition d = DecomposeContactForce(force, rotation[k]);
        lifting[k].push_back(d.lifting);
        normal[k].push_back(d.normal);
        for (int j = 0; j < 3; ++j) raw[k].push_back(static_cast<float>(force[j]));
      }
    }
    // Linear slip on a contact: its lifting force falls (the rule on each contact) while the
    // grasp's total lifting force falls too. A contact that slips sheds load the grasp does not
    // take up, so the object sinks back toward the table; at lift-off off the CoM the load
    // shifts from one contact to the others (the statics' f_B - f_C = m g r / d appears), which
    // drops one contact's force as fast as a slip but keeps the total.
    std::array<LinearSlipDetector, 3> slip{LinearSlipDetector(slip_config), LinearSlipDetector(slip_config),
                                           LinearSlipDetector(slip_config)};
    LinearSlipDetector total_slip(slip_config);
    std::array<bool, 3> slipped_contact{};
    const std::size_t aligned = std::min({lifting[0].size(), lifting[1].size(), lifting[2].size(), times.size()});
    for (std::size_t i = 0; i < aligned; ++i) {
      double total_lifting = 0, total_normal = 0;
      for (std::size_t k = 0; k < 3; ++k) {
        slip[k].Update(times[i], lifting[k][i], normal[k][i]);
        total_lifting += lifting[k][i];
        total_normal += normal[k][i];
      }
      const bool grasp_sheds_load = total_slip.Update(times[i], total_lifting, total_normal);
      for (std::size_t k = 0; k < 3; ++k) slipped_contact[k] |= grasp_sheds_load && slip[k].slipping();
    }
    const auto n = static_cast<std::int64_t>(times.size());
    Tensor lift_forces(DType::kFloat64, {n, 3}), normal_forces(DType::kFloat64, {n, 3});
    Tensor sensor(DType::kFloat32, {n, 3, 3});
    for (std::int64_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < 3; ++k) {
        const auto idx = static_cast<std::size_t>(i);
        if (idx >= lifting[k].size()) continue;
        lift_forces.mutable_values<double>()[static_cast<std::size_t>(3 * i) + k] = lifting[k][idx];
        normal_forces.mutable_values<double>()[static_cast<std::size_t>(3 * i) + k] = normal[k][idx];
        for (std::size_t j = 0; j < 3; ++j) {
          sensor.mutable_values<float>()[static_cast<std::size_t>(9 * i) + 3 * k + j] = raw[k][3 * idx + j];
        }
      }
    }
    lift.Set("time", Value::Of(Tensor::Vector<double>(times)));
    lift.Set("lifting_force", Value::Of(std::move(lift_forces)));  // [T, (A, B, C)] N
    lift.Set("normal_force", Value::Of(std::move(normal_forces)));
    lift.Set("sensor_force", Value::Of(std::move(sensor)));  // [T, finger, xyz] sensor frames
    bool slipped = false;
    std::vector<std::int8_t> flags;
    for (const bool contact_slipped : slipped_contact) {
      flags.push_back(contact_slipped ? 1 : 0);
      slipped |= contact_slipped;
    }
    lift.Set("slip", Value::Of(Tensor::Vector<std::int8_t>(flags)));
    lift.Set("rho_bc", Value::Number(PearsonCorrelation(lifting[1], lifting[2])));
    info.Set("lift", lift);
    truth = Value::Dict();
    truth.Set("object_rise_m", Value::Number(result.object_rise));
    truth.Set("object_tilt_rad", Value::Number(result.object_tilt));
    truth.Set("reached_height", Value::Flag(result.reached_height));
    if (!result.contact) return Outcome::kNoContact;
    return slipped ? Outcome::kSlipped : Outcome::kDone;
  }

  EnvSpec spec_;
  std::unique_ptr<TactileStation> station_;
  TactileStation& scene_ = *station_;
  Eigen::Vector3d point_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> press_direction_;  // set while the last probe holds a contact
};

// --- TactileCell-v0 --------------------------------------------------------------------------

constexpr double kCellControlPeriod = 0.02;  // 50 Hz
constexpr int kCellSubsteps = 20;            // 1 ms physics steps

class TactileCellEnv final : public Env {
 public:
  TactileCellEnv(const EnvConfig& config, std::unique_ptr<TactileStation> station)
      : station_(std::move(station)) {
    spec_.env_id = config.env_id;
    spec_.description = kCellDescription;
    spec_.observation_space = SimStation::ObservationSpace();
    spec_.action_space = Space::Dict({
        // Palm velocity, world frame: linear (m/s) then angular (rad/s). The palm stays in the
        // workspace cuboid; a target the arm cannot reach is held back (info["ik_ok"] false).
        {"palm_velocity", Space::Box(DType::kFloat64, {6}, {-0.2, -0.2, -0.2, -1, -1, -1},
                                     {0.2, 0.2, 0.2, 1, 1, 1})},
        // Proximal angle targets of fingers A, B, C (rad, 0 = straight, positive closes).
        {"fingers", Space::Box(DType::kFloat64, {3}, -0.35, 1.2218)},
        // Grip force limit (N), the Robotiq range.
        {"grip_force", Space::Box(DType::kFloat64, {1}, 15.0, 60.0)},
        // 0 pinch (distal links parallel), 1 exploratory (A straight, B and C curled).
        {"exploratory", Space::Discrete(2)},
    });
    spec_.control_period_s = kCellControlPeriod;
    spec_.physics_substeps = kCellSubsteps;
    spec_.reward_min = 0.0;
    spec_.reward_max = 0.0;
    spec_.options = config.options;
    SimStation::FillMetadata(spec_);
    spec_.metadata.Set("conformance_steps", Value::Integer(40));
  }

  const EnvSpec& spec() const override { return spec_; }

  ResetResult Reset(std::optional<std::uint64_t> seed, const Value& options) override {
    scene_.Reset(seed, options);
    scene_.TakeSamples();
    palm_target_ = scene_.cell().PalmPose();
    ResetResult r;
    r.observation = StationObservation(scene_);
    r.info.Set("ground_truth", scene_.GroundTruth());
    r.info.Set("sim_time", Value::Number(scene_.cell().time_s()));
    return r;
  }

  StepResult Step(const Value& action) override {
    CellHardware& cell = scene_.cell();
    const auto v = action.At("palm_velocity").tensor().ToDoubles();
    const auto fingers = action.At("fingers").tensor().ToDoubles();
    const double grip = action.At("grip_force").tensor().ToDoubles()[0];
    const bool exploratory = action.At("exploratory").integer() == 1;

    Eigen::Isometry3d target = palm_target_;
    const Eigen::Vector3d lin(v[0], v[1], v[2]), ang(v[3], v[4], v[5]);
    target.translation() += lin * kCellControlPeriod;
    target.translation().x() = std::clamp(target.translation().x(), kWorkXMin, kWorkXMax);
    target.translation().y() = std::clamp(target.translation().y(), kWorkYMin, kWorkYMax);
    target.translation().z() = std::clamp(target.translation().z(), kWorkZMin, kWorkZMax);
    if (ang.norm() > 0) {
      target.linear() = Eigen::AngleAxisd(ang.norm() * kCellControlPeriod, ang.normalized()) *
                        palm_target_.linear();
    }
    const auto ik = cell.SolvePalmIk(target, cell.ArmJointPositions());
    if (ik.ok()) {
      palm_target_ = target;
      // Interpolate the joint targets across the control period, at most the joint speeds.
      const JointVector q0 = cell.ArmJointPositions();
      // Cell cycles per control period: 20 physics steps in simulation, fewer on hardware.
      const int cycles = std::max(1, static_cast<int>(std::lround(kCellControlPeriod / cell.config().time_step_s)));
      for (int i = 1; i <= cycles; ++i) {
        cell.SetArmJointTargets(q0 + (*ik.q - q0) * (static_cast<double>(i) / cycles));
        if (i == 1) {
          cell.SetExploratoryMode(exploratory);
          if (!exploratory) {
            for (Finger f : kFingers) cell.SetFingerTarget(f, fingers[static_cast<std::size_t>(f)], grip);
          }
        }
        scene_.primitives().Wait(cell.config().time_step_s);
      }
    } else {
      cell.SetExploratoryMode(exploratory);
      if (!exploratory) {
        for (Finger f : kFingers) cell.SetFingerTarget(f, fingers[static_cast<std::size_t>(f)], grip);
      }
      scene_.primitives().Wait(kCellControlPeriod);
    }
    StepResult r;
    r.observation = StationObservation(scene_);
    r.info.Set("ik_ok", Value::Flag(ik.ok()));
    if (!ik.ok()) r.info.Set("ik_failure", Value::Text(ik.reason));
    r.info.Set("ground_truth", scene_.GroundTruth());
    r.info.Set("sim_time", Value::Number(cell.time_s()));
    scene_.TakeSamples();  // the observation carries the latest; drop the backlog
    return r;
  }

 private:
  EnvSpec spec_;
  std::unique_ptr<TactileStation> station_;
  TactileStation& scene_ = *station_;
  Eigen::Isometry3d palm_target_ = Eigen::Isometry3d::Identity();
};

}  // namespace
}  // namespace tactile

namespace tactile {

Value TactileDefaultOptions() { return DefaultOptionsImpl(); }

void RegisterTactileEnvsOn(Registry& registry, StationFactory factory) {
  registry.Register({"TactileCell-v0", kCellDescription, 3000, TactileDefaultOptions(),
                     [factory](const EnvConfig& c) -> std::unique_ptr<Env> {
                       return std::make_unique<TactileCellEnv>(c, factory(c));
                     }});
  registry.Register({"TactileProbe-v0", kProbeDescription, 64, TactileDefaultOptions(),
                     [factory](const EnvConfig& c) -> std::unique_ptr<Env> {
                       return std::make_unique<TactileProbeEnv>(c, factory(c));
                     }});
}

}  // namespace tactile

void RegisterTactileEnvs(Registry& registry) {
  tactile::RegisterTactileEnvsOn(registry, [](const EnvConfig& c) -> std::unique_ptr<tactile::TactileStation> {
    return std::make_unique<tactile::SimStation>(c);
  });
}

}  // namespace liftgym
