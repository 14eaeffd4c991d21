#include "io/yaml_util.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace hmpc::yaml {

namespace {
// The line of the first node of the latest document.
struct DocumentLines final : YAML::EventHandler {
  int line = -1;
  bool seen = false;
  void at(const YAML::Mark& m) {
    if (!seen) line = m.is_null() ? -1 : m.line + 1;
    seen = true;
  }
  void OnDocumentStart(const YAML::Mark& m) override {
    seen = false;
    line = m.is_null() ? -1 : m.line + 1;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { at(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { at(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    at(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    at(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    at(m);
  }
  void OnMapEnd() override {}
};
}  // namespace

YAML::Node load_one_document(const std::string& text, const std::string& file,
                             const std::string& field) {
  YAML::Node root = YAML::Load(text);
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentLines lines;
  if (parser.HandleNextDocument(lines) && parser.HandleNextDocument(lines))
    throw InputError(file, field,
                     "a second YAML document ('---') follows the first; the file must hold one",
                     lines.line);
  return root;
}

YAML::Node load_text(const std::string& text, const std::string& file) {
  YAML::Node n;
  try {
    n = load_one_document(text, file, "");
  } catch (const YAML::Exception& e) {
    throw InputError(file, "", "malformed YAML: " + e.msg, e.mark.is_null() ? -1 : e.mark.line + 1);
  }
  if (!n || n.IsNull()) throw InputError(file, "", "empty document");
  return n;
}

int line(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.is_null() ? -1 : m.line + 1;
}

namespace {

// false when `n` is not a scalar or does not convert to T (an invalid node
// throws from IsScalar(), hence inside the try).
template <class T>
bool convert(const YAML::Node& n, T& out) {
  try {
    if (!n.IsScalar()) return false;
    out = n.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

template <class T>
T as_scalar(const YAML::Node& n, const std::string& file, const std::string& field,
            const char* expected) {
  T v{};
  if (!convert(n, v)) throw InputError(file, field, expected, line(n));
  return v;
}

}  // namespace

double as_finite_double(const YAML::Node& n, const std::string& file, const std::string& field) {
  const double v = as_scalar<double>(n, file, field, "expected a number");
  if (!std::isfinite(v)) throw InputError(file, field, "expected a finite number", line(n));
  return v;
}

int as_int(const YAML::Node& n, const std::string& file, const std::string& field) {
  return as_scalar<int>(n, file, field, "expected an integer");
}

bool as_bool(const YAML::Node& n, const std::string& file, const std::string& field) {
  return as_scalar<bool>(n, file, field, "expected true or false");
}

std::string as_string(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsScalar()) throw InputError(file, field, "expected a string", line(n));
  return n.as<std::string>();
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

std::string join(const std::vector<std::string>& words, const std::string& separator) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : separator) + w;
  return s;
}

void check_keys(const YAML::Node& map, const std::string& file, const std::string& where,
                const std::vector<std::string>& known, const KeyRules& rules) {
  const Reader r(file, rules);
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    if (rules.refuse_non_names && !kv.first.IsScalar())
      r.fail(where.empty() ? rules.top_field : where, rules.non_name, kv.first);
    const std::string key = kv.first.Scalar();
    const std::string field = where.empty() ? key : where + "." + key;
    if (rules.refuse_duplicates) {
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        r.fail(field, "duplicate key", kv.first);
      seen.push_back(key);
    }
    if (std::find(known.begin(), known.end(), key) == known.end())
      r.fail(field, rules.unknown + r.suggest_listed(key, known), kv.first);
  }
}

Reader::Reader(std::string file, KeyRules rules)
    : file_(std::move(file)), rules_(std::move(rules)) {}

void Reader::fail(const std::string& field, const std::string& msg, const YAML::Node& at) const {
  throw InputError(file_, field, msg, line(at));
}

void Reader::fail(const std::string& field, const std::string& msg, int line) const {
  throw InputError(file_, field, msg, line);
}

void Reader::check_keys(const YAML::Node& map, const std::string& field,
                        const std::vector<std::string>& known) const {
  yaml::check_keys(map, file_, field, known, rules_);
}

void Reader::require_map(const YAML::Node& n, const std::string& field,
                         const std::string& msg) const {
  if (!n.IsMap()) fail(field, msg, n);
}

YAML::Node Reader::require(const YAML::Node& map, const std::string& key,
                           const std::string& field) const {
  const YAML::Node n = map[key];
  if (!n) fail(field, "missing required key '" + key + "'", map);
  return n;
}

double Reader::number(const YAML::Node& n, const std::string& field) const {
  if (!n.IsScalar()) fail(field, "expected a number", n);
  double x = 0;
  if (!convert(n, x)) fail(field, "expected a number, got '" + n.Scalar() + "'", n);
  if (!std::isfinite(x)) fail(field, "must be finite, got '" + n.Scalar() + "'", n);
  return x;
}

double Reader::positive(const YAML::Node& n, const std::string& field) const {
  const double x = number(n, field);
  if (!(x > 0)) fail(field, "must be > 0, got " + n.Scalar(), n);
  return x;
}

double Reader::in_range(const YAML::Node& n, const std::string& field, double lo, double hi,
                        const std::string& unit, bool lo_open) const {
  const double x = number(n, field);
  if (!((lo_open ? x > lo : x >= lo) && x <= hi)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "must be in %c%g, %g]%s%s, got %g", lo_open ? '(' : '[', lo, hi,
                  unit.empty() ? "" : " ", unit.c_str(), x);
    fail(field, msg, n);
  }
  return x;
}

std::string Reader::string(const YAML::Node& n, const std::string& field) const {
  if (!n.IsScalar()) fail(field, "expected a string", n);
  return n.Scalar();
}

std::string Reader::non_empty_string(const YAML::Node& n, const std::string& field) const {
  if (!n.IsScalar() || n.Scalar().empty()) fail(field, "expected a non-empty string", n);
  return n.Scalar();
}

std::vector<double> Reader::numbers(const YAML::Node& n, const std::string& field,
                                    const std::string& msg, int size) const {
  if (!n.IsSequence() || (size >= 0 && n.size() != static_cast<std::size_t>(size)))
    fail(field, msg, n);
  std::vector<double> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

std::string Reader::suggest(const std::string& word, const std::vector<std::string>& known) const {
  return suggestion(word, known, rules_.max_relative);
}

std::string Reader::suggest_listed(const std::string& word,
                                   const std::vector<std::string>& known) const {
  std::string s = suggest(word, known);
  if (!rules_.list_label.empty())
    s += "; " + rules_.list_label + ": " + join(known, rules_.list_separator);
  return s;
}

YAML::Node Reader::document(const std::string& text, const std::string& field) const {
  try {
    return load_one_document(text, file_, field);
  } catch (const YAML::ParserException& e) {
    fail(field, "malformed YAML: " + e.msg, e.mark.is_null() ? -1 : e.mark.line + 1);
  } catch (const YAML::Exception& e) {
    fail(field, std::string("malformed YAML: ") + e.what(), -1);
  }
}

}  // namespace hmpc::yaml
