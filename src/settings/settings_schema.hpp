#pragma once
// Every user setting of the system, declared once (settings_table.cpp): its YAML section and key, the field of
// SystemSettings it sets, type, valid range, unit and a one-line description. That one table drives reading
// (SystemSettings::load), writing (SystemSettings::toYaml), validation and the table in docs/configuration.md,
// so that a setting cannot be read but not written, or documented but not validated.
//
// settings/ sits above every module whose settings struct it names (it includes ilslam/system.hpp), below apps/.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ilslam/system.hpp"
#include "io/errors.hpp"

namespace ilslam {

// The public face of one declared setting (the YAML reading and writing stay inside settings/).
struct SettingInfo {
  std::string section;       // YAML map at the top level ("orb"); empty: a key at the top level itself
  std::string key;           // key inside that map ("features")
  std::string member;        // the SystemSettings field it sets, as written in C++ ("orb.features")
  std::string type;          // integer, real, bool, text, path, one of, list of COCO class names
  std::string range;         // valid values, as the error messages state them ("[1, 20]", "never, always, aware")
  std::string unit;          // px, m, frames, ... (empty: none)
  std::string description;   // one line
  bool required = false;     // must be in the file (camera intrinsics of our layout)
  std::string default_text;  // shown in the docs instead of the default value, when the default is not a constant
  // The value in `s` as the settings file writes it (docs' default column, tests).
  std::function<std::string(const SystemSettings& s)> show;
  // Sets a valid value different from the default: lets tests cover every declared setting without listing them.
  std::function<void(SystemSettings& s)> setExample;

  std::string name() const { return section.empty() ? key : section + "." + key; }
};

// Every declared setting, in the order toYaml writes them.
const std::vector<SettingInfo>& settingsTable();

// Fields of the settings structs that are deliberately not read from files, each with the reason (tests check that
// every field of every settings struct is either declared or listed here).
struct FixedField {
  std::string member;  // as SettingInfo::member ("mapping.lines")
  std::string reason;
};
const std::vector<FixedField>& fieldsNotUserSettable();

// SystemSettings::load with the warnings (ignored ORB-SLAM keys) also handed to the caller. Throws InputError
// ("FILE:LINE: section.key: expected ..., got ...") for any bad value, unknown key or unreadable file.
SystemSettings loadSystemSettings(const std::filesystem::path& file, Warnings* warnings = nullptr);

// SystemSettings::toYaml: our layout, written with YAML::Emitter so that any text value round-trips.
std::string systemSettingsYaml(const SystemSettings& settings);

// The Markdown tables of docs/configuration.md: every setting, and the ORB-SLAM keys understood.
std::string settingsMarkdownTable();
std::string fixedFieldsMarkdownTable();
std::string orbSlamKeysMarkdownTable();

}  // namespace ilslam
