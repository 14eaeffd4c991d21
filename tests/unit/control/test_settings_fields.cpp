// The one description of the controller settings (setting_fields()): it
// covers every field, its ranges hold the defaults and both presets, the
// range checks are validate()'s, and the settings-file writer and reader
// are each other's inverse on random settings (seeded).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hmpc/control/settings.hpp"
#include "hmpc/io/settings_file.hpp"

using namespace hmpc;

namespace {

/// A value inside the field's range, drawn log-uniformly where the range
/// spans decades (positive bounds), uniformly otherwise.
double draw(const SettingField& f, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo = f.min, hi = f.max;
  double x = lo > 0 && hi / lo > 100 ? lo * std::pow(hi / lo, u(rng)) : lo + (hi - lo) * u(rng);
  if (f.type == SettingField::Type::Integer) x = std::round(x);
  if (f.max_open && x >= hi) x = std::nextafter(hi, lo);
  if (f.min_open && x <= lo) x = std::nextafter(lo, hi);
  return x;
}

}  // namespace

TEST(SettingFields, EveryKeyIsUniqueAndFound) {
  std::set<std::string> keys;
  for (const SettingField& f : setting_fields()) {
    EXPECT_TRUE(keys.insert(f.key).second) << f.key;
    EXPECT_EQ(find_setting_field(f.key), &f);
    EXPECT_NE(std::string(f.summary), "") << f.key;
  }
  // Every member of every component: 3 top-level + 6 (task) + 5
  // (regularisation) + 3 (limit margin) + 11 (planner) + 4 (hierarchy) + 7
  // (arm) + 2 (deadline) + 2 (qp).
  EXPECT_EQ(keys.size(), 43u);
  EXPECT_EQ(find_setting_field("no_such_key"), nullptr);
}

TEST(SettingFields, RangesHoldTheDefaultsAndThePresets) {
  for (const Preset p : {Preset::Default, Preset::Paper}) {
    const ControllerSettings s = preset_settings(p);
    for (const SettingField& f : setting_fields()) EXPECT_NO_THROW(f.check(s)) << f.key;
    EXPECT_NO_THROW(s.validate());
  }
}

// Each end of each range: inside passes, just outside is refused by
// validate() with a message that leads with the key.
TEST(SettingFields, ValidateRefusesJustOutsideEachRange) {
  for (const SettingField& f : setting_fields()) {
    if (f.type != SettingField::Type::Real && f.type != SettingField::Type::Integer) continue;
    SCOPED_TRACE(f.key);
    const bool integer = f.type == SettingField::Type::Integer;
    for (const bool low : {true, false}) {
      const double edge = low ? f.min : f.max;
      const bool open = low ? f.min_open : f.max_open;
      const double out = integer ? edge + (low ? -1 : 1)
                                 : (open ? edge : std::nextafter(edge, low ? -HUGE_VAL : HUGE_VAL));
      ControllerSettings s;
      f.set_number(s, out);
      try {
        f.check(s);
        ADD_FAILURE() << "accepted " << out;
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()).rfind(std::string(f.key) + " must be in", 0), 0u)
            << e.what();
      }
      EXPECT_THROW(s.validate(), std::invalid_argument);
    }
    if (!integer) {
      ControllerSettings s;
      f.set_number(s, std::nan(""));
      EXPECT_THROW(f.check(s), std::invalid_argument);
    }
  }
}

TEST(SettingFields, IntegersOutsideIntAreRefusedNotWrapped) {
  const SettingField& f = *find_setting_field("N_h");
  ControllerSettings s;
  EXPECT_THROW(f.set_number(s, 1e20), std::invalid_argument);
  EXPECT_THROW(f.set_number(s, 2.5), std::invalid_argument);
  EXPECT_EQ(s.N_h, ControllerSettings{}.N_h);
}

// Random settings inside every range (and the rules between fields):
// written as a settings file and read back, they are the same settings.
TEST(SettingFields, WriterAndReaderAreInverse) {
  std::mt19937_64 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    ControllerSettings s = preset_settings(trial % 5 == 0 ? Preset::Paper : Preset::Default);
    for (const SettingField& f : setting_fields()) {
      if (s.preset == Preset::Paper) break;  // the forced fields stay
      switch (f.type) {
        case SettingField::Type::Real:
        case SettingField::Type::Integer:
          f.set_number(s, draw(f, rng));
          break;
        case SettingField::Type::Boolean:
          f.set_number(s, static_cast<double>(rng() % 2));
          break;
        case SettingField::Type::Choice: {
          // Any of its names; the hierarchy's other modes change the rules
          // between fields (the paper's, the high level alone).
          if (std::string(f.key) == "hierarchy_mode") {
            f.set_choice(s, rng() % 2 ? "refined" : "shifted_plan");
            break;
          }
          std::vector<std::string> names;
          std::stringstream list(f.choices);
          for (std::string n; std::getline(list, n, '|');) names.push_back(n);
          f.set_choice(s, names[rng() % names.size()]);
          break;
        }
      }
    }
    try {
      s.validate();
    } catch (const std::invalid_argument&) {
      continue;  // a rule between fields (N_l <= N_h, the planner's knots)
    }
    const std::string text = to_settings_yaml(s);
    const ControllerSettings back = parse_controller_settings(text, "written.yaml");
    EXPECT_EQ(to_settings_yaml(back, s), "") << text;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}
