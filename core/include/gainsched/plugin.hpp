#pragma once
// What a plugin exports. A plugin source ends with exactly one of
//
//   GAINSCHED_EXPORT_PLANT(MyPlant, "my_plant", "1.0.0", "one-line summary")
//   GAINSCHED_EXPORT_CONTROLLER(MyController, "my_controller", "1.0.0", "...")
//   GAINSCHED_EXPORT_OPTIMIZER(MyOptimizer, "my_optimizer", "1.0.0", "...")
//   GAINSCHED_EXPORT_ESTIMATOR(MyEstimator, "my_estimator", "1.0.0", "...")
//
// where the class has a constructor taking PlantArgs / ControllerArgs / OptimizerArgs /
// EstimatorArgs. The macro
// exports a descriptor (kind, name, version, the framework ABI version it was built against) and
// a factory. The loader reads the descriptor, refuses a mismatched ABI or kind, and only then
// calls the factory.

#include <cstdint>
#include <memory>

#include "gainsched/controller.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/version.hpp"

namespace gs {

class ConfigNode;

enum class PluginKind : std::uint32_t { plant = 1, controller = 2, optimizer = 3, estimator = 4 };

/// "plant", "controller", "optimizer" or "estimator".
const char* plugin_kind_name(PluginKind kind);

struct PluginDescriptor {
  std::uint32_t abi_version;
  PluginKind kind;
  const char* name;
  const char* version;
  const char* summary;
};

/// What a plant plugin's constructor receives.
struct PlantArgs {
  const ConfigNode& settings;  ///< the plant's `settings:` section (may be empty)
};

using PlantFactory = std::unique_ptr<Plant> (*)(const PlantArgs&);
using ControllerFactory = std::unique_ptr<Controller> (*)(const ControllerArgs&);
using OptimizerFactory = std::unique_ptr<Optimizer> (*)(const OptimizerArgs&);
using EstimatorFactory = std::unique_ptr<Estimator> (*)(const EstimatorArgs&);

inline constexpr const char* kDescriptorSymbol = "gainsched_plugin_descriptor";
inline constexpr const char* kFactorySymbol = "gainsched_plugin_factory";

}  // namespace gs

#define GAINSCHED_PLUGIN_API extern "C" __attribute__((visibility("default")))

// extern "C" gives the factory an unmangled name for dlsym, nothing more: its std::unique_ptr
// goes from one C++ binary to another, built against the same SDK (the descriptor's ABI version
// is checked before the factory is called). clang warns about a C++ return type with C linkage.
#if defined(__clang__)
#define GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_BEGIN \
  _Pragma("clang diagnostic push") _Pragma("clang diagnostic ignored \"-Wreturn-type-c-linkage\"")
#define GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_END _Pragma("clang diagnostic pop")
#else
#define GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_BEGIN
#define GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_END
#endif

#define GAINSCHED_DETAIL_EXPORT(KIND, ARGS, BASE, TYPE, NAME, VERSION, SUMMARY)               \
  GAINSCHED_PLUGIN_API const ::gs::PluginDescriptor* gainsched_plugin_descriptor() {          \
    static const ::gs::PluginDescriptor descriptor{::gs::kAbiVersion, ::gs::PluginKind::KIND, \
                                                   NAME, VERSION, SUMMARY};                   \
    return &descriptor;                                                                       \
  }                                                                                           \
  GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_BEGIN                                            \
  GAINSCHED_PLUGIN_API std::unique_ptr<BASE> gainsched_plugin_factory(const ARGS& args) {     \
    return std::make_unique<TYPE>(args);                                                      \
  }                                                                                           \
  GAINSCHED_DETAIL_CXX_RETURN_WITH_C_LINKAGE_END

#define GAINSCHED_EXPORT_PLANT(TYPE, NAME, VERSION, SUMMARY) \
  GAINSCHED_DETAIL_EXPORT(plant, ::gs::PlantArgs, ::gs::Plant, TYPE, NAME, VERSION, SUMMARY)
#define GAINSCHED_EXPORT_CONTROLLER(TYPE, NAME, VERSION, SUMMARY)                                  \
  GAINSCHED_DETAIL_EXPORT(controller, ::gs::ControllerArgs, ::gs::Controller, TYPE, NAME, VERSION, \
                          SUMMARY)
#define GAINSCHED_EXPORT_OPTIMIZER(TYPE, NAME, VERSION, SUMMARY)                                \
  GAINSCHED_DETAIL_EXPORT(optimizer, ::gs::OptimizerArgs, ::gs::Optimizer, TYPE, NAME, VERSION, \
                          SUMMARY)
#define GAINSCHED_EXPORT_ESTIMATOR(TYPE, NAME, VERSION, SUMMARY)                                \
  GAINSCHED_DETAIL_EXPORT(estimator, ::gs::EstimatorArgs, ::gs::Estimator, TYPE, NAME, VERSION, \
                          SUMMARY)
