#pragma once
// YAML reading helpers shared by every loader (private to the io layer).
// Each throws hmpc::InputError naming the file, the field and the line; the
// wording of each message is the one docs/errors.md lists, so a loader that
// needs other words passes them in (KeyRules, the `msg` arguments) instead of
// growing its own copy of the logic.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc::yaml {

/// The first document of YAML text (YAML::Load; a Null node for none), or
/// an InputError (FILE:LINE: FIELD: ...) when a second document follows
/// ("---"): a file holds one robot, one task, one set of settings. At most
/// two documents are read (yaml-cpp's LoadAll never ends on some malformed
/// input). yaml-cpp's own exceptions pass through.
YAML::Node load_one_document(const std::string& text, const std::string& file,
                             const std::string& field);
/// Parse YAML text (a settings file): empty, malformed or more than one
/// document -> InputError with the line.
YAML::Node load_text(const std::string& text, const std::string& file);
/// 1-based line of a node, -1 when unknown.
int line(const YAML::Node& n);
/// Typed scalar reads: "expected a number" / "expected a finite number",
/// "expected an integer", "expected true or false", "expected a string".
double as_finite_double(const YAML::Node& n, const std::string& file, const std::string& field);
int as_int(const YAML::Node& n, const std::string& file, const std::string& field);
bool as_bool(const YAML::Node& n, const std::string& file, const std::string& field);
std::string as_string(const YAML::Node& n, const std::string& file, const std::string& field);
/// " (did you mean 'x'?)" for the closest of `known` by edit distance, or ""
/// when even that one is more than max(2, key.size() * max_relative) edits away.
std::string suggestion(const std::string& key, const std::vector<std::string>& known,
                       double max_relative = 0.5);
/// The words with `separator` between them ("" for none).
std::string join(const std::vector<std::string>& words, const std::string& separator);

/// How check_keys words its refusals of the keys of one kind of file.
struct KeyRules {
  /// Head of the message for a key not in `known`, before the suggestion.
  std::string unknown = "unknown key";
  /// suggestion() threshold, relative to the length of the word.
  double max_relative = 0.5;
  /// Non-empty: the message ends with "; LABEL: " and the known keys.
  std::string list_label;
  /// Between the known keys of that list.
  std::string list_separator = " ";
  /// "duplicate key" on the second of two equal keys (yaml-cpp silently keeps
  /// the first one otherwise).
  bool refuse_duplicates = true;
  /// A key that is not a scalar (`? [a, b]`) is refused with `non_name`,
  /// naming `where` (or `top_field` at the top level). false: such a key reads
  /// as the empty name and so is refused as unknown.
  bool refuse_non_names = true;
  std::string non_name = "expected a key name";
  std::string top_field;
};

/// Throw on the first key of `map`, in file order, that is not a name, is
/// repeated, or is not in `known` (with a suggestion). `where` is the dotted
/// path of `map` ("" at the top level); the field of a key is where.key.
void check_keys(const YAML::Node& map, const std::string& file, const std::string& where,
                const std::vector<std::string>& known, const KeyRules& rules = {});

/// One YAML file being read. `field` arguments are dotted paths
/// ("limits.velocity", "waypoints[2].rpy"); every refusal is an InputError
/// naming the file, the field and the line of the offending node.
class Reader {
 public:
  explicit Reader(std::string file, KeyRules rules = {});

  [[noreturn]] void fail(const std::string& field, const std::string& msg,
                         const YAML::Node& at) const;
  [[noreturn]] void fail(const std::string& field, const std::string& msg, int line) const;

  /// check_keys() with this file's rules.
  void check_keys(const YAML::Node& map, const std::string& field,
                  const std::vector<std::string>& known) const;
  /// `n` is a map, else `msg`.
  void require_map(const YAML::Node& n, const std::string& field,
                   const std::string& msg = "expected a mapping ({key: value, ...})") const;
  /// map[key], else "missing required key 'KEY'" at the map's line.
  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& field) const;

  /// A finite number: "expected a number" (not a scalar), "expected a number,
  /// got 'X'", "must be finite, got 'X'".
  double number(const YAML::Node& n, const std::string& field) const;
  /// number() > 0, else "must be > 0, got X".
  double positive(const YAML::Node& n, const std::string& field) const;
  /// number() in [lo, hi] (in (lo, hi] when lo_open), else "must be in
  /// [LO, HI] UNIT, got X" (numbers as %g); `unit` may be empty.
  double in_range(const YAML::Node& n, const std::string& field, double lo, double hi,
                  const std::string& unit, bool lo_open = false) const;
  /// A scalar, else "expected a string".
  std::string string(const YAML::Node& n, const std::string& field) const;
  /// A non-empty scalar, else "expected a non-empty string".
  std::string non_empty_string(const YAML::Node& n, const std::string& field) const;
  /// A sequence of number()s named field[i], else `msg` (also when
  /// `size` >= 0 and the sequence has another length).
  std::vector<double> numbers(const YAML::Node& n, const std::string& field, const std::string& msg,
                              int size = -1) const;

  /// The first document of `text` (load_one_document, at `field`), with
  /// YAML's own errors as this file's refusal at `field`: "malformed YAML:
  /// ...", with the line where YAML gives one.
  YAML::Node document(const std::string& text, const std::string& field) const;

  /// suggestion() with this file's threshold.
  std::string suggest(const std::string& word, const std::vector<std::string>& known) const;
  /// suggest() and, if the rules have a list_label, the list of `known`:
  /// what follows "unknown key" in check_keys().
  std::string suggest_listed(const std::string& word, const std::vector<std::string>& known) const;

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  KeyRules rules_;
};

}  // namespace hmpc::yaml
