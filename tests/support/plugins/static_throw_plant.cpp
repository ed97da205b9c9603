// A plant library whose static initialiser throws while it is loaded: a folder scan must list it
// as unusable and go on; loading it by name must end with a message naming the file.
#include <stdexcept>
#include <string_view>

#include "gainsched/plugin.hpp"

namespace {

struct ThrowsWhenLoaded {
  ThrowsWhenLoaded() { throw std::runtime_error("static init"); }
};
const ThrowsWhenLoaded throws_when_loaded;

class NeverBuilt final : public gs::Plant {
 public:
  explicit NeverBuilt(const gs::PlantArgs&) {}
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double>, const gs::PlantInputs&,
                   std::span<double>) const override {}
};

}  // namespace

GAINSCHED_EXPORT_PLANT(NeverBuilt, "static_throw", "0.0.1", "throws from a static initialiser")
