#include "integrators/sundials_glue.hpp"

#include <sundials/sundials_types.h>

#include <algorithm>
#include <climits>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs::detail {

int plant_rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto& data = *static_cast<CallbackData*>(user_data);
  const auto dxdt = as_span(ydot);
  return call_plant(data, dxdt, [&] { data.plant->derivatives(t, as_span(y), data.held, dxdt); });
}

void ignore_sundials_error(int, const char*, const char*, char*, void*) {}

ContextPtr make_context() {
  SUNContext context = nullptr;
  if (SUNContext_Create(nullptr, &context) != 0 || context == nullptr) {
    throw IntegrationError("SUNContext_Create failed");
  }
  return ContextPtr(context);
}

std::string flag_name(FlagNameFunction name_of, int flag) {
  const std::unique_ptr<char, FreeDeleter> name(name_of(flag));
  return name ? std::string(name.get()) : fmt::format("flag {}", flag);
}

void check_setup(std::string_view method, FlagNameFunction name_of, const char* call, int flag) {
  if (flag < 0) {
    throw IntegrationError(
        fmt::format("{}: {} failed with {}", method, call, flag_name(name_of, flag)));
  }
}

void check_created(std::string_view method, const char* call, const void* created) {
  if (created == nullptr)
    throw IntegrationError(fmt::format("{}: {} failed", method, call));
}

long max_steps_of(const IntegratorSettings& settings) {
  return static_cast<long>(
      std::min<std::size_t>(settings.max_steps, static_cast<std::size_t>(LONG_MAX)));
}

std::string interval_failure_reason(std::string_view solver_call, FlagNameFunction name_of,
                                    int flag, int too_much_work, std::size_t max_steps,
                                    bool nonfinite) {
  const std::string flag_text = flag_name(name_of, flag);
  // A non-finite derivative makes the solver retry with ever smaller steps, so such an interval
  // can also end in too much work: say both.
  if (flag == too_much_work) {
    return fmt::format(
        "too many steps: max_steps = {} internal steps did not reach the end of the interval "
        "({}){}",
        max_steps, flag_text,
        nonfinite ? "; the plant's derivative was not finite on some attempted steps" : "");
  }
  if (nonfinite) {
    return fmt::format("the plant's derivative is not finite just beyond this point ({})",
                       flag_text);
  }
  return fmt::format("{} failed with {}", solver_call, flag_text);
}

}  // namespace gs::detail
