#include "model_description.hpp"

#include <cstdlib>
#include <map>

#include <fmt/format.h>
#include <pugixml.hpp>

#include "gainsched/error.hpp"

namespace gs::fmu {
namespace {

std::optional<double> number_attribute(const pugi::xml_node& node, const char* name,
                                       const std::string& variable, const std::string& fmu) {
  const pugi::xml_attribute attribute = node.attribute(name);
  if (!attribute)
    return std::nullopt;
  const char* text = attribute.value();
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    throw ConfigError(
        fmt::format("FMU '{}': modelDescription.xml: variable '{}': {}=\"{}\" is "
                    "not a number",
                    fmu, variable, name, text));
  }
  return value;
}

std::size_t index_attribute(const pugi::xml_node& node, const char* name, std::size_t count,
                            const std::string& fmu) {
  const long long index = node.attribute(name).as_llong(0);
  if (index < 1 || static_cast<std::size_t>(index) > count) {
    throw ConfigError(fmt::format(
        "FMU '{}': modelDescription.xml: {} {}=\"{}\" is not a ScalarVariable index (1 to {})", fmu,
        node.name(), name, node.attribute(name).value(), count));
  }
  return static_cast<std::size_t>(index - 1);
}

std::optional<Interface> read_interface(const pugi::xml_node& root, const char* element) {
  const pugi::xml_node node = root.child(element);
  if (!node)
    return std::nullopt;
  return Interface{node.attribute("modelIdentifier").value(),
                   node.attribute("providesDirectionalDerivative").as_bool(false),
                   node.attribute("canHandleVariableCommunicationStepSize").as_bool(false)};
}

}  // namespace

std::optional<std::size_t> ModelDescription::find(const std::string& name) const {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    if (variables[i].name == name)
      return i;
  }
  return std::nullopt;
}

ModelDescription read_model_description(const std::filesystem::path& file, const std::string& fmu) {
  pugi::xml_document document;
  const pugi::xml_parse_result parsed = document.load_file(file.c_str());
  if (parsed.status == pugi::status_file_not_found) {
    throw ConfigError(
        fmt::format("FMU '{}' holds no modelDescription.xml at its top level: it "
                    "is not an FMU",
                    fmu));
  }
  if (!parsed) {
    throw ConfigError(
        fmt::format("FMU '{}': modelDescription.xml is not valid XML ({} at byte "
                    "{})",
                    fmu, parsed.description(), parsed.offset));
  }
  const pugi::xml_node root = document.child("fmiModelDescription");
  if (!root) {
    throw ConfigError(fmt::format(
        "FMU '{}': modelDescription.xml has no <fmiModelDescription> root element", fmu));
  }
  ModelDescription model;
  model.fmi_version = root.attribute("fmiVersion").value();
  model.model_name = root.attribute("modelName").value();
  model.guid = root.attribute("guid").value();
  model.event_indicators = root.attribute("numberOfEventIndicators").as_ullong(0);
  model.model_exchange = read_interface(root, "ModelExchange");
  model.co_simulation = read_interface(root, "CoSimulation");

  std::map<std::string, std::string> type_units;
  for (const pugi::xml_node type : root.child("TypeDefinitions").children("SimpleType")) {
    if (const pugi::xml_node real = type.child("Real"))
      type_units[type.attribute("name").value()] = real.attribute("unit").value();
  }

  // ScalarVariable indices (1-based in the XML) of every variable, Real or not, to Real indices.
  std::vector<std::optional<std::size_t>> real_index;
  for (const pugi::xml_node node : root.child("ModelVariables").children("ScalarVariable")) {
    const std::string name = node.attribute("name").value();
    const pugi::xml_node real = node.child("Real");
    if (!real) {
      model.other_variables.push_back(name);
      real_index.emplace_back();
      continue;
    }
    RealVariable variable;
    variable.name = name;
    variable.value_reference = node.attribute("valueReference").as_uint(0);
    variable.causality = node.attribute("causality").as_string("local");
    variable.variability = node.attribute("variability").as_string("continuous");
    variable.description = node.attribute("description").value();
    variable.unit = real.attribute("unit").value();
    if (variable.unit.empty()) {
      const auto declared = type_units.find(real.attribute("declaredType").value());
      if (declared != type_units.end())
        variable.unit = declared->second;
    }
    variable.start = number_attribute(real, "start", name, fmu);
    variable.min = number_attribute(real, "min", name, fmu);
    variable.max = number_attribute(real, "max", name, fmu);
    if (real.attribute("derivative")) {
      // Resolved below, once every variable is known.
      variable.derivative_of = real.attribute("derivative").as_ullong(0);
    }
    if (variable.causality == "independent")
      model.time_unit = variable.unit;
    real_index.push_back(model.variables.size());
    model.variables.push_back(std::move(variable));
  }
  for (auto& variable : model.variables) {
    if (!variable.derivative_of)
      continue;
    const std::size_t xml_index = *variable.derivative_of;
    if (xml_index < 1 || xml_index > real_index.size() || !real_index[xml_index - 1]) {
      throw ConfigError(
          fmt::format("FMU '{}': modelDescription.xml: '{}' is the derivative of "
                      "ScalarVariable {}, which is no Real variable",
                      fmu, variable.name, xml_index));
    }
    variable.derivative_of = *real_index[xml_index - 1];
  }
  for (const pugi::xml_node unknown :
       root.child("ModelStructure").child("Derivatives").children("Unknown")) {
    const std::size_t xml_index = index_attribute(unknown, "index", real_index.size(), fmu);
    const auto index = real_index[xml_index];
    if (!index || !model.variables[*index].derivative_of) {
      throw ConfigError(
          fmt::format("FMU '{}': modelDescription.xml: ModelStructure/Derivatives "
                      "lists ScalarVariable {}, which is no state derivative",
                      fmu, xml_index + 1));
    }
    model.derivatives.push_back(*index);
  }
  return model;
}

}  // namespace gs::fmu
