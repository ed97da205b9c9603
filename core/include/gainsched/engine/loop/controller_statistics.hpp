#pragma once
// What Controller::statistics() reports, merged over the controllers of several rollouts and
// threads, and put in the form the summaries show.
//
// The convention every controller's statistics follow: a number is a count (solves, failures),
// and merging adds them; an array of numbers is a sample (one solve time per step), and merging
// appends them in the order given, so counts are the same whatever the thread count; a string is a
// label (which integrator), kept when the same and listed once each otherwise. A summary
// shows each sample as {"median", "p95", "max"} (nearest-rank quantiles), under the same key.

#include <span>

#include <nlohmann/json.hpp>

namespace gs {

/// Adds `more` into `total` (both objects as statistics() returns them; `total` may be empty).
/// Error when a key is a count in one and a sample in the other.
void merge_statistics(nlohmann::json& total, const nlohmann::json& more);

/// `statistics` with every sample replaced by its median, 95th percentile and maximum.
nlohmann::json summarize_statistics(const nlohmann::json& statistics);

/// The nearest-rank quantile q (in [0, 1]) of `sorted` (ascending); 0 when empty.
double nearest_rank_quantile(std::span<const double> sorted, double q);

}  // namespace gs
