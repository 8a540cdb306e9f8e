#include "geomloss/trainers/given_train_options.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

namespace geomloss::trainers {
namespace {

const TrainOption& setting_option(const std::string& name) {
  const TrainOption* o = find_train_option(name);
  if (o == nullptr || o->scope == TrainOption::Scope::kStoredOnly) {
    throw std::invalid_argument("not a `geomloss train` option (see geomloss train --help)");
  }
  if (std::holds_alternative<std::monostate>(o->member)) {
    throw std::invalid_argument("an option of one process's command line, not a setting of the training");
  }
  return *o;
}

bool integral_member(const TrainOption& o) {
  return std::holds_alternative<int TrainSettings::*>(o.member) ||
         std::holds_alternative<std::int64_t TrainSettings::*>(o.member) ||
         std::holds_alternative<std::uint64_t TrainSettings::*>(o.member);
}

// The text a JSON value of the table's form is written as on a command line.
std::string command_text(const nlohmann::json& v) {
  if (v.is_number_float()) return fmt::format("{:g}", v.get<double>());
  if (v.is_number()) return v.dump();
  if (v.is_string()) return v.get<std::string>();
  return "";  // null: an unset optional setting
}

void check_number(const TrainOption& o, double v) {
  using Type = TrainOption::Check::Type;
  const auto& c = o.check;
  if (c.type == Type::kPositive && !(v > 0)) throw std::invalid_argument("expected a positive number");
  if (c.type == Type::kNonNegative && !(v >= 0)) throw std::invalid_argument("expected a number >= 0");
  if (c.type == Type::kRange && !(v >= c.lo && v <= c.hi)) {
    throw std::invalid_argument(fmt::format("expected a number in [{:g}, {:g}]", c.lo, c.hi));
  }
  if (std::holds_alternative<std::uint64_t TrainSettings::*>(o.member) && v < 0) {
    throw std::invalid_argument("expected a number >= 0");
  }
}

}  // namespace

void GivenTrainOptions::set(const std::string& name, const nlohmann::json& value) {
  const TrainOption& o = setting_option(name);
  switch (o.kind) {
    case TrainOption::Kind::kFlag:
      if (!value.is_boolean()) throw std::invalid_argument("a flag: expected true or false");
      break;
    case TrainOption::Kind::kNumber: {
      if (!value.is_number()) throw std::invalid_argument("expected a number");
      const double v = value.get<double>();
      if (integral_member(o) && (!std::isfinite(v) || v != std::floor(v))) {
        throw std::invalid_argument("expected an integer");
      }
      check_number(o, v);
      if (!integral_member(o) && std::strtod(fmt::format("{:g}", v).c_str(), nullptr) != v) {
        throw std::invalid_argument(fmt::format(
            "{} has more significant digits than the step's command line writes ({:g}): give at most six", v, v));
      }
      break;
    }
    case TrainOption::Kind::kWord:
      if (!value.is_string()) throw std::invalid_argument("expected a string");
      if (o.check.type == TrainOption::Check::Type::kMembers) {
        const auto& m = o.check.members;
        if (std::find(m.begin(), m.end(), value.get<std::string>()) == m.end()) {
          throw std::invalid_argument(fmt::format("expected one of {}", fmt::join(m, ", ")));
        }
      }
      break;
  }
  // Integers arrive as JSON numbers of either form (2e3 is 2000).
  if (integral_member(o) && value.is_number_float()) {
    o.set(settings_, nlohmann::json(static_cast<std::int64_t>(value.get<double>())));
  } else {
    o.set(settings_, value);
  }
  if (std::find(names_.begin(), names_.end(), o.name) == names_.end()) names_.push_back(o.name);
}

void GivenTrainOptions::erase(const std::string& name) {
  const TrainOption& o = setting_option(name);
  names_.erase(std::remove(names_.begin(), names_.end(), o.name), names_.end());
  o.set(settings_, o.get(TrainSettings{}));
}

GivenTrainOptions GivenTrainOptions::merged(const GivenTrainOptions& over) const {
  GivenTrainOptions out = *this;
  for (const std::string& name : over.names_) {
    const TrainOption& o = setting_option(name);
    o.set(out.settings_, o.get(over.settings_));
    if (std::find(out.names_.begin(), out.names_.end(), name) == out.names_.end()) out.names_.push_back(name);
  }
  return out;
}

bool GivenTrainOptions::has(const std::string& name) const {
  const TrainOption* o = find_train_option(name);
  return o != nullptr && std::find(names_.begin(), names_.end(), o->name) != names_.end();
}

bool GivenTrainOptions::flag(const std::string& name) const {
  const TrainOption& o = setting_option(name);
  return o.kind == TrainOption::Kind::kFlag && o.get(settings_).get<bool>();
}

std::string GivenTrainOptions::text(const std::string& name) const {
  const TrainOption& o = setting_option(name);
  if (o.kind == TrainOption::Kind::kFlag) return "";
  return command_text(o.get(settings_));
}

std::vector<std::string> GivenTrainOptions::args() const {
  std::vector<std::string> args;
  for (const std::string& name : names_) {
    const TrainOption& o = setting_option(name);
    if (o.kind == TrainOption::Kind::kFlag) {
      if (o.get(settings_).get<bool>()) args.push_back("--" + name);
      continue;
    }
    args.push_back("--" + name);
    args.push_back(command_text(o.get(settings_)));
  }
  return args;
}

}  // namespace geomloss::trainers
