#include "liftgym/bridge/station/hardware_station.h"

#include <cstdio>

#include "liftgym/env/errors.h"

namespace liftgym::bridge::station {

namespace {

std::string Fixed(double x, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

// What the operator is asked to place, in words, from the reset options.
std::string PlacementRequest(const Value& options) {
  for (const auto& key : options.keys()) {
    if (key != "object" && key != "object_file" && key != "object_description" && key != "object_pose") {
      Fail(ErrorCode::kInvalidArgument, "reset option '" + key +
                                            "' is unknown; known: object, object_file, object_description, "
                                            "object_pose");
    }
  }
  std::string what = "the object";
  if (const Value* d = options.Find("object_description"); d && d->is_dict()) {
    const Value* name = d->Find("name");
    what = name && name->kind() == Value::Kind::kText ? "the object '" + name->text() + "'" : "the described object";
  } else if (const Value* f = options.Find("object_file"); f && f->kind() == Value::Kind::kText && !f->text().empty()) {
    what = "the object described in " + f->text();
  } else if (const Value* o = options.Find("object"); o && o->kind() == Value::Kind::kText) {
    what = o->text();
  }
  if (const Value* p = options.Find("object_pose")) {
    const auto xs = p->tensor().ToDoubles();
    if (xs.size() != 3) {
      Fail(ErrorCode::kInvalidArgument, "reset option 'object_pose' must hold 3 numbers (x, y, theta)");
    }
    what += " at x " + Fixed(xs[0], 3) + " m, y " + Fixed(xs[1], 3) + " m, theta " + Fixed(xs[2], 3) + " rad";
  } else {
    namespace l = tactile::layout;
    what += " on the table (centre within x " + Fixed(l::kObjectXMin, 2) + ".." + Fixed(l::kObjectXMax, 2) +
            " m, y " + Fixed(l::kObjectYMin, 2) + ".." + Fixed(l::kObjectYMax, 2) + " m, main axis within " +
            Fixed(l::kYawRange, 2) + " rad of x)";
  }
  return "place " + what + " and confirm";
}

}  // namespace

HardwareStation::HardwareStation(cell::HardwareCell& cell, OperatorDesk& desk, StationOptions options,
                                 std::function<void()> on_close)
    : cell_(cell), desk_(desk), options_(options), on_close_(std::move(on_close)), primitives_(cell) {
  primitives_.set_step_observer([this] { RecordSample(); });
}

HardwareStation::~HardwareStation() {
  try {
    cell_.Hold("env closed");
  } catch (...) {
    // Not connected or faulted: the arm holds anyway.
  }
  if (on_close_) on_close_();
}

void HardwareStation::Reset(std::optional<std::uint64_t> /*seed*/, const Value& options) {
  // The hardware draws nothing from the seed: the operator places the object.
  const std::string request = PlacementRequest(options);
  if (const auto fault = cell_.fault()) {
    Fail(ErrorCode::kAborted, "the cell is stopped by a safety fault (" + fault->message +
                                  "); the operator must recover it (recover NAME) before a reset");
  }
  MoveHome();
  if (!desk_.TakeConfirmation(request)) {
    desk_.Request(request);
    Fail(ErrorCode::kUnavailable,
         "waiting for the operator: " + request + "; reset again once they have confirmed");
  }
  confirmed_object_ = request;
  for (auto& s : samples_) s.clear();
  counters_ = {};
  latest_ = {};
}

void HardwareStation::MoveHome() {
  cell_.SetSpeedScale(options_.reset_speed_scale);
  cell_.SetExploratoryMode(false);
  for (tactile::Finger f : tactile::kFingers) cell_.SetFingerTarget(f, cell_.PinchAngleForGap(f, 0.04), 15.0);
  const bool reached = primitives_.MovePalmLinear(
      tactile::Primitives::PalmDown(Eigen::Vector2d(options_.home_x, options_.home_y), 0.0, options_.home_height),
      options_.reset_palm_speed);
  cell_.SetSpeedScale(1.0);
  if (!reached) {
    Fail(ErrorCode::kFailedPrecondition,
         "the home pose is not reachable in a straight line from where the arm is; the operator must "
         "move the arm (teach pendant) and reset again");
  }
  primitives_.Wait(0.2);
  cell_.Hold("at home");
  // Fingers open in the air at home: the episode's zero, as the simulation's DAQs take it.
  cell_.ZeroSensors("reset, at home with the fingers open");
}

void HardwareStation::RecordSample() {
  // Every DAQ sample of the cycle (1 kHz against the arm's 125 Hz), each once: the observer
  // runs after each Step, which takes the cycle's samples from the streams.
  if (cell_.sensor_cycle() == recorded_cycle_) return;
  recorded_cycle_ = cell_.sensor_cycle();
  for (tactile::Finger f : tactile::kFingers) {
    const auto k = static_cast<std::size_t>(f);
    for (tactile::OptoForceSample s : cell_.LastCycleSamples(f)) {
      s.counter = ++counters_[k];  // samples since the episode began, the first being 1
      samples_[k].push_back(s);
      latest_[k] = s;
    }
  }
}

std::array<std::vector<tactile::OptoForceSample>, 3> HardwareStation::TakeSamples() {
  std::array<std::vector<tactile::OptoForceSample>, 3> out;
  for (std::size_t k = 0; k < 3; ++k) out[k].swap(samples_[k]);
  return out;
}

std::array<std::optional<tactile::OptoForceSample>, 3> HardwareStation::LatestSamples() const { return latest_; }

Value HardwareStation::GroundTruth() const {
  Value truth = Value::Dict();
  truth.Set("available", Value::Flag(false));
  truth.Set("backend", Value::Text("hardware"));
  truth.Set("operator_confirmed", Value::Text(confirmed_object_));
  return truth;
}

void RegisterHardwareTactileEnvs(Registry& registry, cell::HardwareCell& cell, OperatorDesk& desk,
                                 StationOptions options) {
  struct Lease {
    std::mutex mutex;
    std::string holder;
  };
  auto lease = std::make_shared<Lease>();
  tactile::RegisterTactileEnvsOn(
      registry, [&cell, &desk, options, lease](const EnvConfig& config) -> std::unique_ptr<tactile::TactileStation> {
        const std::string who = config.requester.empty() ? std::string("in-process") : config.requester;
        {
          std::lock_guard lock(lease->mutex);
          if (!lease->holder.empty()) {
            Fail(ErrorCode::kUnavailable, "the cell is commanded by " + lease->holder +
                                              " (one commanding client at a time); it must close its env first");
          }
          lease->holder = who;
        }
        cell.set_client_id(who);
        return std::make_unique<HardwareStation>(cell, desk, options, [lease] {
          std::lock_guard lock(lease->mutex);
          lease->holder.clear();
        });
      });
}

}  // namespace liftgym::bridge::station
