// A first-order plant whose model fails, by an exception in derivatives(), on the nodes where
// GAINSCHED_TEST_FAULTY_NODE is set: a distributed run must end with rank 0 naming the rank
// whose evaluations failed, while the same plant works everywhere else.
#include <cstdlib>
#include <stdexcept>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class FaultyNodePlant final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  explicit FaultyNodePlant(const gs::PlantArgs& args)
      : faulty_(std::getenv("GAINSCHED_TEST_FAULTY_NODE") != nullptr) {
    args.settings.allow_only({});
    declare_state({"x", "1", "output", 0.0});
    declare_input({"u", "1", "input", -10.0, 10.0, 0.0});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    if (faulty_)
      throw std::runtime_error("the model library of this node is missing");
    dxdt[0] = -x[0] + held.inputs[0];
  }

 private:
  bool faulty_;
};

}  // namespace

GAINSCHED_EXPORT_PLANT(FaultyNodePlant, "faulty_node", "0.0.1",
                       "fails where GAINSCHED_TEST_FAULTY_NODE is set")
