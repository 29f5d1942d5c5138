// `softgrasp fit shape SCAN --units m|mm [--out OBJECT.yaml] [--like PRESET] [--mass-kg M] [--mu MU] [--json]`:
// a superquadric fitted to a scan (mesh or point cloud), written as an object file the planner
// reads (mesh/superquadric_fit.hpp). Hooked into `softgrasp fit` by cmd_fit.cpp with one call.
#pragma once

#include "command.hpp"

/// Adds the `shape` subcommand to `fit` and wraps command.run so that it runs when `shape` was
/// chosen (call it after command.run is set).
void add_fit_shape_subcommand(CLI::App& fit, softgrasp::cli::Command& command);
