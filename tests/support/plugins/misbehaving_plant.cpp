// dx/dt = (u - x) / 0.5 until t > 0.25, where its derivatives break the rule `fault` names:
//   none           keeps every rule
//   throw          throws std::runtime_error("boom from derivatives")
//   throw_int      throws an int
//   abort          calls abort()
//   null_write     writes through a null pointer (SIGSEGV)
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

// UBSan (the sanitizer build) would stop at the store with its own report before the SIGSEGV
// this plugin exists to cause: the crash handler is what is under test. (The GNU spelling, because
// gcc and clang both take it; [[gnu::no_sanitize_undefined]] is gcc's alone.)
__attribute__((noinline, no_sanitize("undefined"))) void write_one_through(int* pointer) {
  int* volatile target = pointer;  // volatile: the compiler may not drop or move the store
  *target = 1;
}

class MisbehavingPlant final : public gs::Plant {
 public:
  explicit MisbehavingPlant(const gs::PlantArgs& args)
      : fault_(args.settings.get_string("fault", "none")) {
    args.settings.allow_only({"fault"});
    declare_state({.name = "x", .unit = "1", .description = "x", .initial = 0.0});
    declare_input(
        {.name = "u", .unit = "1", .description = "u", .lower = -10, .upper = 10, .nominal = 0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double t, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    if (t > 0.25) {
      if (fault_ == "throw")
        throw std::runtime_error("boom from derivatives");
      if (fault_ == "throw_int")
        throw 7;
      if (fault_ == "abort")
        std::abort();
      if (fault_ == "null_write")
        write_one_through(null_);
    }
    dxdt[0] = (held.inputs[0] - x[0]) / 0.5;
  }

 private:
  std::string fault_;
  int* volatile null_ = nullptr;
};

}  // namespace

GAINSCHED_EXPORT_PLANT(MisbehavingPlant, "misbehaving", "0.0.1",
                       "a first-order plant whose derivatives break the rule its settings name")
