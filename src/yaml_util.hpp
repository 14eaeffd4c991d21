#pragma once
// YAML reading helpers shared by every loader (private to the library).
// Each throws hmpc::InputError naming the file, the field and the line.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc::yaml {

/// Parse a file; unreadable or malformed -> InputError with the line.
YAML::Node load_file(const std::filesystem::path& file);
/// 1-based line of a node, -1 when unknown.
int line(const YAML::Node& n);
double as_finite_double(const YAML::Node& n, const std::string& file, const std::string& field);
int as_int(const YAML::Node& n, const std::string& file, const std::string& field);
bool as_bool(const YAML::Node& n, const std::string& file, const std::string& field);
std::string as_string(const YAML::Node& n, const std::string& file, const std::string& field);
/// A sequence of finite numbers; `expected_size` < 0 accepts any length.
std::vector<double> as_double_list(const YAML::Node& n, const std::string& file,
                                   const std::string& field, int expected_size = -1);
/// " (did you mean 'x'?)" for the closest of `known` by edit distance, or ""
/// when even that one is more than max(2, key.size() * max_relative) edits away.
std::string suggestion(const std::string& key, const std::vector<std::string>& known,
                       double max_relative = 0.5);
/// Throw on a key of `map` not in `known` (with a suggestion).
void check_keys(const YAML::Node& map, const std::string& file, const std::string& where,
                const std::vector<std::string>& known);

}  // namespace hmpc::yaml
