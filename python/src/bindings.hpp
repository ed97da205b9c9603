#pragma once
// The pieces of the `gainsched._gainsched` extension module, one binding function per concept.

#include <memory>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/thread_pool.hpp"

namespace gs::python {

namespace py = pybind11;

/// A loaded experiment shared by everything made from it (environments, plants), so that a
/// Python object never outlives the experiment its C++ object points into.
using SharedExperiment = std::shared_ptr<Experiment>;

/// An experiment's plant, keeping the experiment alive.
class PythonPlant {
 public:
  explicit PythonPlant(SharedExperiment experiment) : experiment_(std::move(experiment)) {}
  const Plant& plant() const { return experiment_->plant(); }
  const std::string& plugin() const { return experiment_->plant_plugin(); }
  const std::vector<double>& experiment_parameters() const {
    return experiment_->loop().parameters;
  }

 private:
  SharedExperiment experiment_;
};

/// "(3,)", "(2, 4)": an array's shape for messages.
inline std::string shape_of(const py::handle& array) {
  return py::str(array.attr("shape")).cast<std::string>();
}

/// `threads=` above ThreadPool::kMaxThreads (what `--threads` refuses) refused before any work,
/// with the engine's own message: a pool that is too large throws before starting a thread.
inline void check_threads(std::size_t threads) {
  if (threads > ThreadPool::kMaxThreads)
    ThreadPool refused(threads);
}

void bind_errors(py::module_& m);
void bind_experiment(py::module_& m);
void bind_plant(py::module_& m);
void bind_environment(py::module_& m);
/// linear_analysis (linear_analysis_bindings.cpp).
void bind_linear_analysis(py::module_& m);
void bind_estimation(py::module_& m);
/// run, steady_states and rga (study_bindings.cpp).
void add_study_methods(py::class_<Experiment, SharedExperiment>& experiment);
/// design, operating_points and optimal_bound (design_bindings.cpp).
void add_design_methods(py::class_<Experiment, SharedExperiment>& experiment);

}  // namespace gs::python
