#include "hmpc/io/case_file.hpp"

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <tuple>

#include "hmpc/common.hpp"
#include "io/input_file.hpp"
#include "io/yaml_util.hpp"

namespace hmpc {

namespace {

std::vector<CaseEntry> parse_cases(const yaml::Reader& P, const YAML::Node& list,
                                   const std::string& field, const std::filesystem::path& base,
                                   std::size_t& total) {
  std::vector<CaseEntry> out;
  if (list.IsNull()) return out;  // `heldout:` with nothing after it
  if (!list.IsSequence())
    P.fail(field, "expected a list of cases ([{robot:, task:, speed:}, ...])", list);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    const YAML::Node c = list[i];
    P.require_map(c, f, "expected a case ({robot: FILE, task: FILE, speed: S})");
    P.check_keys(c, f, {"robot", "task", "speed"});
    if (++total > CaseFileLimits::max_cases)
      P.fail(f, "more than " + std::to_string(CaseFileLimits::max_cases) + " cases", c);
    CaseEntry e;
    e.field = f;
    e.line = yaml::line(c);
    const auto path = [&](const char* key) {
      const std::filesystem::path p = P.non_empty_string(P.require(c, key, f), f + "." + key);
      return p.is_absolute() ? p : base / p;
    };
    e.robot = path("robot");
    e.task = path("task");
    if (const YAML::Node s = c["speed"])
      e.speed = P.in_range(s, f + ".speed", 0.0, kMaxTaskSpeed, "", /*lo_open=*/true);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

CaseList parse_case_list(const std::string& text, const std::filesystem::path& source) {
  const yaml::Reader P(source.string());
  const YAML::Node root = P.document(text, "yaml");
  if (!root || root.IsNull()) P.fail("yaml", "empty file; expected training: and heldout:", 1);
  P.require_map(root, "yaml", "expected a mapping (training:, heldout:)");
  P.check_keys(root, "", {"training", "heldout"});
  const std::filesystem::path base = source.parent_path();
  CaseList l;
  std::size_t total = 0;
  l.training = parse_cases(P, P.require(root, "training", "training"), "training", base, total);
  if (l.training.empty()) P.fail("training", "needs at least one case", root["training"]);
  if (const YAML::Node h = root["heldout"]) l.heldout = parse_cases(P, h, "heldout", base, total);
  // A case listed twice would count twice in the objective.
  std::map<std::tuple<std::string, std::string, double>, const CaseEntry*> seen;
  for (const auto* list : {&l.training, &l.heldout})
    for (const CaseEntry& e : *list) {
      const auto key = std::make_tuple(e.robot.lexically_normal().string(),
                                       e.task.lexically_normal().string(), e.speed);
      const auto [it, fresh] = seen.emplace(key, &e);
      if (!fresh) P.fail(e.field, "the same case as " + it->second->field, e.line);
    }
  return l;
}

CaseList load_case_list(const std::filesystem::path& yaml_file) {
  return parse_case_list(io::read_input_text(yaml_file, CaseFileLimits::max_bytes, "case"),
                         yaml_file);
}

}  // namespace hmpc
