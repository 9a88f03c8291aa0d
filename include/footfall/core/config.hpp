#pragma once
// Configuration: one plain struct per module with defaults in its member initialisers. A struct
// describes its fields once, in `void visitFields(ConfigVisitor&)`, and gets YAML loading (with
// unknown-key errors naming key, file and line), dotted overrides and YAML printing for free.
//
//   struct FusionConfig {
//     double voxel_size_m = 0.01;
//     void visitFields(ConfigVisitor& v) { v.field("voxel_size_m", voxel_size_m, "TSDF voxel edge"); }
//   };
//
// Loading is layered: each file or override is read onto the struct in turn and only changes
// the keys it names.

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace footfall {

class ConfigVisitor {
 public:
  virtual ~ConfigVisitor() = default;
  virtual void field(std::string_view key, bool& value, std::string_view help) = 0;
  virtual void field(std::string_view key, int& value, std::string_view help) = 0;
  virtual void field(std::string_view key, double& value, std::string_view help) = 0;
  virtual void field(std::string_view key, std::string& value, std::string_view help) = 0;
  virtual void field(std::string_view key, std::vector<double>& value, std::string_view help) = 0;
  /// A string restricted to `choices`; any other value is a config error listing them.
  virtual void choice(std::string_view key, std::string& value, std::initializer_list<std::string_view> choices,
                      std::string_view help) = 0;

  /// Nested struct under `key` (anything with visitFields).
  template <class Section>
  void section(std::string_view key, Section& s, std::string_view help = {}) {
    beginSection(key, help);
    s.visitFields(*this);
    endSection();
  }

 protected:
  virtual void beginSection(std::string_view key, std::string_view help) = 0;
  virtual void endSection() = 0;
};

using ConfigVisitFn = std::function<void(ConfigVisitor&)>;

namespace detail {
void readConfigFile(const std::filesystem::path& file, const ConfigVisitFn& visit);
void readConfigString(std::string_view yaml, std::string_view source_name, const ConfigVisitFn& visit);
void applyConfigOverride(std::string_view assignment, const ConfigVisitFn& visit);
std::string writeConfigYaml(const ConfigVisitFn& visit);
}  // namespace detail

/// Reads a YAML file onto `config`. Keys absent from the file keep their current values.
/// Throws Error(Input) if the file is missing, Error(Config) for malformed YAML (with file and
/// line), unknown keys (naming key and file) and values of the wrong type.
template <class T>
void readConfigFile(const std::filesystem::path& file, T& config) {
  detail::readConfigFile(file, [&](ConfigVisitor& v) { config.visitFields(v); });
}

template <class T>
void readConfigString(std::string_view yaml, std::string_view source_name, T& config) {
  detail::readConfigString(yaml, source_name, [&](ConfigVisitor& v) { config.visitFields(v); });
}

/// Applies one dotted override "section.key=value" (value is parsed as YAML, so lists work:
/// "fusion.volume_size_m=[4,4,2]").
template <class T>
void applyConfigOverride(std::string_view assignment, T& config) {
  detail::applyConfigOverride(assignment, [&](ConfigVisitor& v) { config.visitFields(v); });
}

/// The effective configuration as YAML, each field commented with its help text.
template <class T>
std::string configToYaml(const T& config) {
  T copy = config;  // visitFields takes non-const references
  return detail::writeConfigYaml([&](ConfigVisitor& v) { copy.visitFields(v); });
}

}  // namespace footfall
