// hmpc settings: every controller setting with its default, range and
// meaning, as a settings file to start from or as docs/settings.md's table.
#include <cstdio>
#include <memory>

#include "cli_common.hpp"

namespace hmpc::cli {

Command add_settings_command(CLI::App& app) {
  struct Args {
    bool markdown = false, common = false;
    std::string preset;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "settings", "every controller setting: default, range, meaning (a settings file to edit)");
  c->add_flag("--markdown", a->markdown, "the table of docs/settings.md instead");
  c->add_flag("--common", a->common,
              "only the settings a user normally changes (docs/formulation.md's table)");
  add_preset_option(c, a->preset);
  return {c, [a] {
            if (a->markdown) {
              std::fputs(settings_markdown(a->common).c_str(), stdout);
              return 0;
            }
            if (a->common) throw InputError("", "--common", "goes with --markdown");
            const ControllerSettings s = settings_from("", a->preset);
            std::printf("# hmpc controller settings (docs/settings.md); every key is optional.\n");
            if (s.preset != Preset::Default) std::printf("preset: %s\n", to_string(s.preset));
            for (const SettingField& f : setting_fields())
              std::printf("# %s; %s\n%s: %s\n", f.summary, f.range_text().c_str(), f.key,
                          f.text(s).c_str());
            return 0;
          }};
}

}  // namespace hmpc::cli
