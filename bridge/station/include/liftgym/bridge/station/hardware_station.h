// The tactile envs (TactileCell-v0, TactileProbe-v0) on the real cell: a TactileStation over a
// HardwareCell, and the registry that serves them under the simulator's ids with the same spaces.
//
// Reset on hardware: the arm moves home slowly (a quarter of the configured joint speeds), the
// fingers open, and the operator is asked to place (or relocate) the object the reset names.
// Until they confirm, reset answers UNAVAILABLE with the request in words ("waiting for the
// operator: place object02 ...") - a status the client sees at once, not a timeout; the client
// resets again once the operator has confirmed. Nothing else in an episode needs the operator.
//
// One commanding client at a time: the registry hands out one env on the cell; a second make,
// from anyone, is refused (UNAVAILABLE) until the first env is closed.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "liftgym/bridge/cell/hardware_cell.h"
#include "liftgym/bridge/station/operator_desk.h"
#include "tactile/tactile_station.h"

namespace liftgym::bridge::station {

struct StationOptions {
  /// Palm home above the table (world, m), the same as the simulation's.
  double home_x = tactile::layout::kHomeX, home_y = tactile::layout::kHomeY,
         home_height = tactile::layout::kHomeHeight;
  /// Palm speed (m/s) and joint-speed scale of the reset move.
  double reset_palm_speed = 0.05;
  double reset_speed_scale = 0.25;
};

class HardwareStation final : public tactile::TactileStation {
 public:
  /// `on_close` runs when the station is destroyed (the registry's lease).
  HardwareStation(cell::HardwareCell& cell, OperatorDesk& desk, StationOptions options = {},
                  std::function<void()> on_close = {});
  ~HardwareStation() override;
  HardwareStation(const HardwareStation&) = delete;
  HardwareStation& operator=(const HardwareStation&) = delete;

  /// Options: "object", "object_file", "object_description" name what the operator is asked to
  /// place, "object_pose" (x, y, theta) where; anything else is refused by name.
  void Reset(std::optional<std::uint64_t> seed, const Value& options) override;
  tactile::CellHardware& cell() override { return cell_; }
  tactile::Primitives& primitives() override { return primitives_; }
  std::array<std::vector<tactile::OptoForceSample>, 3> TakeSamples() override;
  std::array<std::optional<tactile::OptoForceSample>, 3> LatestSamples() const override;
  /// {"available": false, "backend": "hardware", "object": what the operator confirmed}.
  Value GroundTruth() const override;

 private:
  void RecordSample();
  void MoveHome();

  cell::HardwareCell& cell_;
  OperatorDesk& desk_;
  StationOptions options_;
  std::function<void()> on_close_;
  tactile::Primitives primitives_;
  std::string confirmed_object_;
  std::uint64_t recorded_cycle_ = 0;
  std::array<std::uint64_t, 3> counters_{};
  std::array<std::vector<tactile::OptoForceSample>, 3> samples_;
  std::array<std::optional<tactile::OptoForceSample>, 3> latest_;
};

/// Serves TactileCell-v0 and TactileProbe-v0 on `cell` through `registry`, one env at a time.
/// The requester of each make goes into the cell's safety log as the commanding client.
void RegisterHardwareTactileEnvs(Registry& registry, cell::HardwareCell& cell, OperatorDesk& desk,
                                 StationOptions options = {});

}  // namespace liftgym::bridge::station
