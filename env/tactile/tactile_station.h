// What the tactile envs (TactileCell-v0, TactileProbe-v0) run on: a station is the cell plus its
// fingertip sensor streams, reset behaviour and (in simulation) ground truth. The simulation's
// station rebuilds the Bullet cell on reset; the hardware bridge's station (bridge/) drives the
// real devices and waits for the operator to place the object. Both envs are registered over a
// station factory, so the simulator and the bridge serve the same ids with the same spaces.
//
// Include as "tactile/tactile_station.h" with <project>/env on the include path.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "liftgym/env/env.h"
#include "liftgym/env/registry.h"
#include "tactile/cell_hardware.h"
#include "tactile/optoforce_sensor.h"
#include "tactile/primitives.h"

namespace liftgym::tactile {

/// The tactile cell's layout as its envs publish it (world frame, table top z = 0), one place
/// for the simulation, the digital twin and the hardware station: where the object's centre may
/// lie and how far its main axis may turn from world +x, and the palm's home at reset.
namespace layout {
inline constexpr double kObjectXMin = 0.70, kObjectXMax = 0.80;  // m
inline constexpr double kObjectYMin = -0.08, kObjectYMax = 0.08;  // m
inline constexpr double kYawRange = 0.35;                         // rad, either way
inline constexpr double kHomeX = 0.75, kHomeY = 0.0;              // m, palm above the range
inline constexpr double kHomeHeight = 0.35;                       // m, palm above the table
}  // namespace layout

class TactileStation {
 public:
  virtual ~TactileStation() = default;
  /// Starts an episode: the arm at its home pose, fingers open, sensors zeroed, the object in
  /// place. Options as TactileProbe-v0 documents them; a station that cannot honour one (the
  /// hardware cannot choose the object) throws kInvalidArgument or kUnimplemented naming it.
  virtual void Reset(std::optional<std::uint64_t> seed, const Value& options) = 0;
  virtual CellHardware& cell() = 0;
  /// The motion primitives on cell(); their step observer records the sensor streams.
  virtual Primitives& primitives() = 0;
  /// Fingertip sensor samples (A, B, C) since the last call, in time order.
  virtual std::array<std::vector<OptoForceSample>, 3> TakeSamples() = 0;
  /// The newest sample of each fingertip sensor, if any.
  virtual std::array<std::optional<OptoForceSample>, 3> LatestSamples() const = 0;
  /// info["ground_truth"]: the simulation's truth; a hardware station returns what it knows
  /// (e.g. {"available": false}).
  virtual Value GroundTruth() const = 0;
};

/// Makes a station for an env's config (options and seed as the registry passes them).
using StationFactory = std::function<std::unique_ptr<TactileStation>(const EnvConfig&)>;

/// Default make options of the tactile envs.
Value TactileDefaultOptions();

/// Registers TactileCell-v0 and TactileProbe-v0 with stations from `factory`.
void RegisterTactileEnvsOn(Registry& registry, StationFactory factory);

}  // namespace liftgym::tactile
