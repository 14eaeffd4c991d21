#include "yaml_util.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace hmpc::yaml {

YAML::Node load_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "", "cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    YAML::Node n = YAML::Load(ss.str());
    if (!n || n.IsNull()) throw InputError(file.string(), "", "empty document");
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(file.string(), "", "malformed YAML: " + e.msg,
                     e.mark.is_null() ? -1 : e.mark.line + 1);
  }
}

int line(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.is_null() ? -1 : m.line + 1;
}

double as_finite_double(const YAML::Node& n, const std::string& file, const std::string& field) {
  double v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(file, field, "expected a number", line(n));
  }
  if (!std::isfinite(v)) throw InputError(file, field, "expected a finite number", line(n));
  return v;
}

int as_int(const YAML::Node& n, const std::string& file, const std::string& field) {
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    return n.as<int>();
  } catch (const YAML::Exception&) {
    throw InputError(file, field, "expected an integer", line(n));
  }
}

bool as_bool(const YAML::Node& n, const std::string& file, const std::string& field) {
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw InputError(file, field, "expected true or false", line(n));
  }
}

std::string as_string(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsScalar()) throw InputError(file, field, "expected a string", line(n));
  return n.as<std::string>();
}

std::vector<double> as_double_list(const YAML::Node& n, const std::string& file,
                                   const std::string& field, int expected_size) {
  if (!n.IsSequence()) throw InputError(file, field, "expected a list of numbers", line(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(as_finite_double(n[i], file, field + "[" + std::to_string(i) + "]"));
  if (expected_size >= 0 && static_cast<int>(out.size()) != expected_size)
    throw InputError(
        file, field,
        "expected " + std::to_string(expected_size) + " values, got " + std::to_string(out.size()),
        line(n));
  return out;
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string suggestion(const std::string& key, const std::vector<std::string>& known,
                       double max_relative) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : known) {
    const std::size_t d = edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  const auto limit = std::max<std::size_t>(
      2, static_cast<std::size_t>(static_cast<double>(key.size()) * max_relative));
  if (best.empty() || best_d > limit) return "";
  return " (did you mean '" + best + "'?)";
}

void check_keys(const YAML::Node& map, const std::string& file, const std::string& where,
                const std::vector<std::string>& known) {
  for (const auto& kv : map) {
    if (!kv.first.IsScalar())
      throw InputError(file, where, "expected a key name", line(kv.first));
    const std::string key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      const std::string field = where.empty() ? key : where + "." + key;
      throw InputError(file, field, "unknown key" + suggestion(key, known), line(kv.first));
    }
  }
}

}  // namespace hmpc::yaml
