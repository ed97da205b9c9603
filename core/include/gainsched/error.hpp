#pragma once
// The exception types of gainsched. Every type has its key function defined in the core library,
// so a plugin that throws one and the engine that catches it agree on its type_info.

#include <stdexcept>
#include <string>

namespace gs {

/// Base of every error gainsched throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  ~Error() override;
};

/// Bad input: an experiment file, a policy file or a command-line value that cannot be used.
/// The CLI exits with status 2 for these.
class ConfigError : public Error {
 public:
  explicit ConfigError(const std::string& message);
  ~ConfigError() override;
};

/// A numerical integration that could not advance a plant over a control interval.
class IntegrationError : public Error {
 public:
  explicit IntegrationError(const std::string& message);
  ~IntegrationError() override;
};

/// Base of the plugin loader's errors.
class PluginError : public Error {
 public:
  explicit PluginError(const std::string& message);
  ~PluginError() override;
};

/// No plugin of the requested kind and name was found on the search path.
class PluginNotFoundError : public PluginError {
 public:
  explicit PluginNotFoundError(const std::string& message);
  ~PluginNotFoundError() override;
};

/// The library is a plugin of another kind than the one asked for.
class PluginKindError : public PluginError {
 public:
  explicit PluginKindError(const std::string& message);
  ~PluginKindError() override;
};

/// The plugin was built against an incompatible version of the framework.
class PluginAbiError : public PluginError {
 public:
  explicit PluginAbiError(const std::string& message);
  ~PluginAbiError() override;
};

/// Code inside a plugin threw; the message starts with the plugin's name.
class PluginFailure : public PluginError {
 public:
  explicit PluginFailure(const std::string& message);
  ~PluginFailure() override;
};

}  // namespace gs
