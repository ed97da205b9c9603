#pragma once
// `gainsched analyze linear EXPERIMENT --controller NAME --at VAR=VALUE ... [--plot] [--out DIR]
// [--force]`: the linear analysis of a PID-type controller's loops at an operating point
// (gainsched/engine/design/linear_analysis.hpp): linear.json, margins.csv and, with --plot,
// bode.png and step_responses.png.

#include "design_command.hpp"

namespace gs::cli {

/// Run by `analyze`, whose --controller, --at, --out, --force and --plot `options` carries.
int analyze_linear(const DesignOptions& options);

}  // namespace gs::cli
