#include "train_options.h"

#include <stdexcept>
#include <type_traits>

namespace geomloss::apps {

namespace tr = geomloss::trainers;

CLI::Option* add_train_option(CLI::App* cmd, tr::TrainSettings& s, const tr::TrainOption& option) {
  const std::string flag = "--" + option.name;
  return std::visit(
      [&](auto member) -> CLI::Option* {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate> || std::is_same_v<M, tr::LossKind tr::TrainSettings::*>) {
          throw std::logic_error(flag + " is not registered from the option table");
        } else if constexpr (std::is_same_v<M, bool tr::TrainSettings::*>) {
          return cmd->add_flag(flag, s.*member, option.help);
        } else {
          auto& value = s.*member;
          using T = std::decay_t<decltype(value)>;
          CLI::Option* o = cmd->add_option(flag, value, option.help);
          using Type = tr::TrainOption::Check::Type;
          const tr::TrainOption::Check& c = option.check;
          if (c.type == Type::kPositive) o->check(CLI::PositiveNumber);
          if (c.type == Type::kNonNegative) o->check(CLI::NonNegativeNumber);
          if (c.type == Type::kMembers) o->check(CLI::IsMember(c.members));
          if (c.type == Type::kRange) {
            // CLI11 names the range by its bounds' type (INT or FLOAT): the setting's.
            if constexpr (std::is_integral_v<T>) o->check(CLI::Range(static_cast<T>(c.lo), static_cast<T>(c.hi)));
            else o->check(CLI::Range(c.lo, c.hi));
          }
          if (option.show_default) o->capture_default_str();
          return o;
        }
      },
      option.member);
}

void add_train_run_options(CLI::App* cmd, tr::TrainSettings& s) {
  for (const tr::TrainOption& o : tr::train_option_table()) {
    if (o.scope == tr::TrainOption::Scope::kRun) add_train_option(cmd, s, o);
  }
  cmd->get_option("--iterations")->excludes(cmd->get_option("--epochs"));
}

std::vector<std::string> given_train_run_options(const CLI::App& cmd) {
  std::vector<std::string> args;
  for (const tr::TrainOption& o : tr::train_option_table()) {
    if (o.scope != tr::TrainOption::Scope::kRun) continue;
    const CLI::Option* option = cmd.get_option("--" + o.name);
    if (option->count() == 0) continue;
    if (o.kind == tr::TrainOption::Kind::kFlag) {
      args.push_back("--" + o.name);
      continue;
    }
    for (const std::string& value : option->results()) args.insert(args.end(), {"--" + o.name, value});
  }
  return args;
}

}  // namespace geomloss::apps
