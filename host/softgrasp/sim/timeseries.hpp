#pragma once
// The simulator's time series (the CSV of `softgrasp sim`): one row per output instant.
// Columns: t_s, object_x_m, object_y_m, object_z_m, object orientation (quaternion w x y z),
// object velocity, per finger its joints' q and qd, per contact the penetration, normal force,
// tangential force, the reaction force on the object (world x, y, z), torsion and the slip flag,
// then the controller's channels (A.10's grasp force, A.12's position force, A.19's engagement)
// and the diagnostics (energy, max penetration, slip events).

#include <string>
#include <vector>

#include "softgrasp/sim/simulator.hpp"

namespace softgrasp {

std::vector<std::string> timeseries_columns(const SimModel& m, const SimData& d);

/// Evaluates the state (simulator.hpp evaluate) and returns the row matching the columns.
std::vector<double> timeseries_row(const SimModel& m, SimData& d);

/// CSV text of a header and rows (%.9g).
std::string csv_header(const std::vector<std::string>& columns);
std::string csv_row(const std::vector<double>& row);

}  // namespace softgrasp
