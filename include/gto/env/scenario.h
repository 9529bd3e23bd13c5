/// @file
/// Planning scenarios: a forest, start and goal poses and the car, read from and written to
/// JSON files.
///
/// Format (one JSON object; lengths in m, angles in rad, unknown fields are errors so that a
/// misspelt one is not silently ignored):
///
///     {
///       "name":   "forest-150",                  optional, default ""
///       "bounds": [xmin, ymin, xmax, ymax],      required, xmin < xmax, ymin < ymax
///       "trees":  [[x, y, r], ...],              required unless "generate" is given
///       "generate": { ... },                     instead of "trees": a seeded forest
///       "start":  [x, y, theta],                 required
///       "goal":   [x, y, theta],                 required
///       "car":    {"rho": 5, "speed": 1},        optional, both fields optional (defaults)
///       "margin": 0                              optional: vehicle radius, clearance required
///     }
///
/// "generate" takes the fields of ForestParams except bounds (the scenario's are used):
/// "trees" (integer), "density", "minRadius", "maxRadius", "clearStart" [x, y] and
/// "clearGoal" [x, y] (default: the start's and goal's positions), "clearRadius", "minGap",
/// "seed" (unsigned integer), "maxAttempts" (integer); each is optional.
///
/// Checks (ScenarioError, the message starting with the file name): unreadable file, JSON
/// syntax (with the parser's line and column), missing or unknown fields, wrong types,
/// non-finite numbers, bad bounds, trees with a non-positive radius (by index), rho or speed
/// <= 0, margin < 0, a start or goal pose outside the bounds or closer than margin to a tree
/// (which tree, by how much). Files are written with every double in its shortest exact
/// form, so save then load gives back the same numbers bit for bit; a generated forest is
/// written as its trees.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "gto/env/forest.h"

namespace gto::env {

/// A bad scenario file or text; the message names the file (or origin) and what is wrong.
class ScenarioError : public std::runtime_error {
 public:
  /// std::runtime_error's constructors: the message is the whole report.
  using std::runtime_error::runtime_error;
};

/// A planning problem in a forest.
struct Scenario {
  /// A scenario in this forest; the other fields keep their defaults until set.
  explicit Scenario(Forest2D f, std::array<double, 3> s = {}, std::array<double, 3> g = {})
      : forest(std::move(f)), start(s), goal(g) {}

  Forest2D forest;                ///< trees and bounds
  std::array<double, 3> start{};  ///< start pose (x [m], y [m], theta [rad])
  std::array<double, 3> goal{};   ///< goal pose (x [m], y [m], theta [rad])
  double rho = 5.0;               ///< minimum turning radius [m], > 0
  double speed = 1.0;             ///< forward speed [m/s], > 0
  double margin = 0.0;            ///< vehicle radius [m]: the clearance a pose needs, >= 0
  std::string name;               ///< free text
};

/// Reads and checks a scenario file; throws ScenarioError.
Scenario loadScenario(const std::string& path);
/// Parses and checks scenario JSON; origin names the source in messages. Throws ScenarioError.
Scenario parseScenario(const std::string& jsonText, const std::string& origin = "<string>");
/// Checks a scenario as loading does (poses finite, inside the bounds and clear of the trees by
/// margin; rho, speed, margin); throws ScenarioError with origin in the message.
void validateScenario(const Scenario& scenario, const std::string& origin = "<scenario>");
/// The scenario as JSON text in the format above (trees listed, never "generate"); no checks.
std::string scenarioToJson(const Scenario& scenario);
/// Checks the scenario (validateScenario) and writes it to path; throws ScenarioError.
void saveScenario(const Scenario& scenario, const std::string& path);

/// The demos' default problem: a generated square forest (side size [m], trees trees, seed)
/// with start and goal clearings in opposite corners (5% in from each), both headings 45 deg,
/// turning radius rho [m]. Throws as generateForest and validateScenario do.
Scenario cornerToCornerScenario(double size, int trees, double rho, std::uint64_t seed);

}  // namespace gto::env
