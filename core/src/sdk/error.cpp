#include "gainsched/error.hpp"

namespace gs {

Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::~Error() = default;
ConfigError::ConfigError(const std::string& message) : Error(message) {}
ConfigError::~ConfigError() = default;
IntegrationError::IntegrationError(const std::string& message) : Error(message) {}
IntegrationError::~IntegrationError() = default;
PluginError::PluginError(const std::string& message) : Error(message) {}
PluginError::~PluginError() = default;
PluginNotFoundError::PluginNotFoundError(const std::string& message) : PluginError(message) {}
PluginNotFoundError::~PluginNotFoundError() = default;
PluginKindError::PluginKindError(const std::string& message) : PluginError(message) {}
PluginKindError::~PluginKindError() = default;
PluginAbiError::PluginAbiError(const std::string& message) : PluginError(message) {}
PluginAbiError::~PluginAbiError() = default;
PluginFailure::PluginFailure(const std::string& message) : PluginError(message) {}
PluginFailure::~PluginFailure() = default;

}  // namespace gs
