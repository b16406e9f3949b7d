// Geometry exploration by touch (Sec. III-A of shared/papers/tactile-com-exploration.md): finger
// A stretched out as the exploratory finger, B and C curled; its OptoForce dome is pushed along a
// direction until it touches something (contact point, |f_A| above a small threshold) and slid
// along the touched face under a small pressing force until it leaves it (separate point, |f_A|
// below a threshold). Two contact points give a vertical side face, separate points its edges.
//
// Include as "tactile/exploration.h" with <project>/env on the include path.
//
// Conventions: world frame, SI units. The dome's "vertex" is the origin of finger A's sensor
// frame (TactileCell::SensorFrame): the point of the undeformed dome furthest along its outward
// normal. During exploration the palm points down (palm z = world -z) and finger A's dome normal
// (palm -x) is horizontal, along the "facing" direction.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "tactile/primitives.h"
#include "tactile/tactile_cell.h"

namespace liftgym::tactile {

/// One physics step of an exploratory motion.
struct ExplorationSample {
  double time_s = 0.0;
  double travel = 0.0;                               ///< m along the motion from its start
  Eigen::Vector3d vertex = Eigen::Vector3d::Zero();  ///< world position of finger A's vertex
  /// Finger A's sensor reading (DomeForceSensor, N): z is the normal (pressing) force.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  /// Its largest reading during the cycle (DomeForceSensorPeak): what a probe stops on.
  Eigen::Vector3d peak_force = Eigen::Vector3d::Zero();
};

/// Puts the gripper in exploratory mode and runs the cell (through `primitives`, so its step
/// observer sees every step) until finger A's vertex stops moving in the palm frame and B and C
/// are curled (proximal angle >= 1 rad) and still, at most max_wait_s. A real gripper first
/// changes mode (about 0.5 s) and then moves its fingers (about 1 s end to end): until B and C
/// are curled they hang straight down and would sweep through the object. Returns the vertex's sensor frame in the palm frame, constant from then on while
/// the finger is unloaded.
Eigen::Isometry3d SettleExploratoryFinger(CellHardware& cell, Primitives& primitives,
                                          double max_wait_s = 3.0);

/// The palm pose that puts finger A's sensor frame origin at `vertex` with the dome facing along
/// the horizontal part of `facing` and the palm pointing down. Only the translation of
/// `palm_from_sensor` (as returned by SettleExploratoryFinger) is used: finger A straight, its
/// dome normal is palm -x. `facing` must not be vertical.
Eigen::Isometry3d PalmPoseForVertex(const Eigen::Isometry3d& palm_from_sensor,
                                    const Eigen::Vector3d& vertex, const Eigen::Vector3d& facing);

/// Moves the palm in a straight line (Primitives::MovePalmLinear, mean speed `speed` in m/s) to
/// the pose that puts finger A's vertex at `vertex`, dome facing `facing`, without watching the
/// sensor: free-space moves to a starting position and retreats. Settles the exploratory finger
/// first. False when the path is out of the arm's reach.
bool MoveVertexTo(CellHardware& cell, Primitives& primitives, const Eigen::Vector3d& vertex,
                  const Eigen::Vector3d& facing, double speed);

/// A guarded move of the exploratory sensor from a point on the starting plane toward the
/// target plane.
struct ProbeRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< vertex position to start from (world)
  /// Unit motion direction (world), e.g. -x. Its horizontal part is also the dome's facing.
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitX();
  double max_travel = 0.05;        ///< m: the target plane's distance from the start
  /// m/s while watching for contact; the contact point is good to about one step of travel
  /// (speed x time step), and the first-touch force grows with it (damping).
  double speed = 0.02;
  double contact_threshold = 0.3;  ///< N: contact once |f_A| exceeds it (the paper's bar f_eps)
  double approach_speed = 0.1;     ///< m/s for the free move to `start`
};

struct ProbeResult {
  bool reachable = true;  ///< false: the start or the path is out of reach (failure says which)
  std::string failure;
  bool contact = false;
  /// Where the dome's vertex met the surface (world), valid when contact is true. A step's
  /// reading is the impulse that stopped the pose before it from overlapping the surface
  /// (Bullet solves the contacts of the pose a step starts from), so this is the vertex of the
  /// last sample that read no force at all: on the surface to within a step of travel (0.02 mm
  /// at 20 mm/s). Not corrected by force / dome stiffness: at first touch the reading is the
  /// contact's damping against the approach speed (about 2 N at 20 mm/s on object 1), not a
  /// compression of the dome, and F / k would move the point about 0.7 mm too far back.
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  /// The vertex at the step whose reading crossed the threshold (world), uncorrected.
  Eigen::Vector3d contact_vertex = Eigen::Vector3d::Zero();
  /// m from contact_point to contact_vertex along the direction: how far the vertex moved
  /// between touching and the reading that detected the touch.
  double detection_lag = 0.0;
  double travel = 0.0;       ///< m the vertex moved along `direction` until contact or the end
  std::vector<ExplorationSample> samples;  ///< every step of the guarded move
};

/// Moves finger A's vertex to `start` (free move), then along `direction` at `speed` until
/// |f_A| > contact_threshold or `max_travel`, and stops there (the dome stays on the contact,
/// ready for Slide). Gripper in exploratory mode throughout.
ProbeResult Probe(CellHardware& cell, Primitives& primitives, const ProbeRequest& request);

/// Sliding the dome along a face from a contact, pressing with a small normal force (the
/// paper's footnote 2: a non-zero contact force during the entire movement).
struct SlideRequest {
  /// Unit direction to slide along (world), parallel to the face: horizontal along it or up.
  /// Its part along `press_direction` is removed.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  /// Unit direction into the face (world, horizontal): minus the face's outward normal, e.g.
  /// from FaceFromContacts, or the probe's direction. The dome keeps the facing it has.
  Eigen::Vector3d press_direction = -Eigen::Vector3d::UnitX();
  double speed = 0.02;        ///< m/s along `direction`
  double max_travel = 0.1;    ///< m along `direction`
  /// N the pressing law holds. Small, so that the slide neither pushes the object over the
  /// table (held at 0.5 N toward its end, object 1 turned by about 1 mm) nor sinks the dome deep.
  double normal_force = 0.2;
  /// m/s of pressing per N of force error: the proportional law moves the vertex along
  /// press_direction at press_gain * (normal_force - f_n). Slow on purpose: past an edge the
  /// force falls, and a fast law would chase the dome around the edge.
  double press_gain = 0.002;
  double max_press_speed = 0.002;   ///< m/s, bound of the pressing rate
  double max_press_offset = 0.002;  ///< m, bound of the pressing depth from the start
  double separate_threshold = 0.05;  ///< N: separated once |f_A| falls below it (underline f_eps)
  /// m slid with |f_A| below the threshold before the slide calls it separated (the separate
  /// point stays where the force fell): a dip that the pressing law recovers is not an edge.
  double separate_travel = 0.005;
  /// s for reaching normal_force before sliding: the pressing law closes a 0.4 mm gap in 1 s.
  double press_timeout_s = 2.0;
};

struct SlideResult {
  bool reachable = true;
  std::string failure;
  bool started = false;    ///< normal_force was reached before sliding
  bool separated = false;  ///< |f_A| fell below the threshold within max_travel
  /// The paper's separate point: the vertex at the last pose in contact (world), i.e. the pose
  /// whose overlap produced the last reading above the threshold (one step before it). Valid
  /// when separated. Not moved back by a dome-radius model: see exploration.cc.
  Eigen::Vector3d separate_point = Eigen::Vector3d::Zero();
  double travel = 0.0;  ///< m slid along `direction`
  std::vector<ExplorationSample> samples;  ///< every step of the press and the slide
};

/// Presses finger A's dome onto the face it touches (along press_direction) until |f_A|
/// reaches normal_force, then slides along `direction` holding normal_force with a
/// proportional law on the pressing depth, until |f_A| < separate_threshold. Stops the arm
/// there, just past the edge. Gripper in exploratory mode throughout.
SlideResult Slide(CellHardware& cell, Primitives& primitives, const SlideRequest& request);

// ---------------------------------------------------------------------------------------------
// Faces and edges from touched points.

/// A vertical plane: the points p with (p - point) . normal = 0; normal horizontal, unit,
/// pointing out of the object (toward where the sensor came from).
struct VerticalFace {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();

  /// Signed distance of p from the plane, positive outside.
  double Distance(const Eigen::Vector3d& p) const { return (p - point).dot(normal); }
  /// Horizontal unit vector in the plane (normal x up).
  Eigen::Vector3d Along() const { return normal.cross(Eigen::Vector3d::UnitZ()); }
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const { return p - Distance(p) * normal; }
};

/// A straight edge: point + t direction.
struct Edge {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit
};

/// The vertical face through two contact points on it (the paper: side faces of a cuboid are
/// perpendicular to the table, so two points suffice). `probe_direction` is the direction the
/// sensor moved to touch it; the normal is the horizontal perpendicular of the line through the
/// points that points against it. Empty when the points are less than 1 mm apart horizontally.
std::optional<VerticalFace> FaceFromContacts(const Eigen::Vector3d& first,
                                             const Eigen::Vector3d& second,
                                             const Eigen::Vector3d& probe_direction);

/// The vertical edge of `face` through a separate point found by sliding horizontally.
Edge VerticalEdgeAt(const VerticalFace& face, const Eigen::Vector3d& separate_point);
/// The horizontal edge of `face` at the height of a separate point found by sliding up (top
/// edge) or down.
Edge HorizontalEdgeAt(const VerticalFace& face, const Eigen::Vector3d& separate_point);
/// Where a vertical and a horizontal edge of the same face meet: a vertex of the face.
Eigen::Vector3d EdgeCorner(const Edge& vertical, const Edge& horizontal);

}  // namespace liftgym::tactile
