#pragma once
// The MeasurementModel an estimator is built with, from the sensors a loop declares: what the
// experiment gives each controller's `estimator:`.

#include "gainsched/estimator.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/measurement.hpp"
#include "gainsched/plant.hpp"

namespace gs {

/// Without a `measurements:` section: every state, measure_every_state(). With one: each
/// sensor's state (plant order), its noise as a standard deviation (a uniform band a is
/// a / sqrt(3)), combined in quadrature with the loop's `noise:` where that noise is on the
/// measurement rather than in the state (the two are added to the same value).
MeasurementModel sensor_model(const Plant& plant, const LoopSettings& loop,
                              const Measurements& sensors);

}  // namespace gs
