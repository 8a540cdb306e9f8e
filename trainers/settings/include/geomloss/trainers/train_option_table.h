// The one table of `geomloss train`'s options: each option's name, the setting it fills, its
// help text and check, whether settings.json stores it, whether a resumed run may change it and
// whether the ranks of a data-parallel run may differ in it. The command line (train, sweep-beta),
// settings.json both ways, the resume rule, the ranks' agreement and the experiment plans' checks
// are all made from it, so they cannot drift apart. Free of LibTorch and of CLI11.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {

static_assert(std::is_same_v<std::size_t, std::uint64_t>, "the table stores size_t and uint64_t settings alike");

struct TrainOption {
  // Where the option appears: among the options every run of train and sweep-beta takes
  // (kRun), only on `train` (kTrain: which data, which run, which loss), only on the command
  // line of one process (kProcess: not a setting, e.g. --resume), or only in settings.json
  // (kStoredOnly: no flag).
  enum class Scope { kRun, kTrain, kProcess, kStoredOnly };
  enum class Kind { kFlag, kNumber, kWord };
  struct Check {
    enum class Type { kNone, kPositive, kNonNegative, kRange, kMembers } type = Type::kNone;
    double lo = 0, hi = 0;
    std::vector<std::string> members;
  };
  using Member = std::variant<std::monostate, bool TrainSettings::*, int TrainSettings::*, std::int64_t TrainSettings::*,
                              std::uint64_t TrainSettings::*, double TrainSettings::*, std::string TrainSettings::*,
                              std::filesystem::path TrainSettings::*, LossKind TrainSettings::*>;

  std::string name;  // the long option without dashes ("s-lr"); settings.json's key has '_' ("s_lr")
  Scope scope = Scope::kRun;
  Kind kind = Kind::kNumber;
  Member member;     // the setting it fills (monostate for kProcess)
  std::string help;
  Check check;
  bool show_default = true;      // --help shows the default
  bool stored = true;            // in settings.json
  bool resume_may_change = false;  // a --resume may give another value (threads, device, budget)
  bool rank_local = false;       // data-parallel ranks may differ (their files, threads, device)
  bool null_when_empty = false;  // settings.json writes "" (or NaN) as null

  std::string json_key() const;
  // The setting's value in settings.json's form (null for kProcess).
  nlohmann::json get(const TrainSettings& s) const;
  // Sets the setting from settings.json's form; nlohmann::json::exception for a wrong type.
  void set(TrainSettings& s, const nlohmann::json& value) const;
};

// Every option, in `geomloss train --help` order, then the stored-only settings.
const std::vector<TrainOption>& train_option_table();
// The entry of `name` (long name without dashes, or settings.json's key); nullptr when none.
const TrainOption* find_train_option(const std::string& name);

// The long option names of `geomloss train` (without the leading dashes), in --help order; a
// test keeps it equal to the command's --help.
const std::vector<std::string>& train_option_names();
// The long option names of `geomloss pretrain`, in --help order (a plan's pretraining jobs take
// these, not train's: a test keeps it equal to the command's --help).
const std::vector<std::string>& pretrain_option_names();
// Options of train that are flags (no value), and those whose value is a number.
bool is_train_flag(const std::string& name);
bool is_train_number(const std::string& name);

// A resumed run given options that differ from its stored settings: one line per option,
// "--NAME GIVEN (the run has STORED)", for each stored option in `given_names` that a resume may
// not change and whose value in `given` differs from `stored`'s. Paths compare as the files
// they name.
std::vector<std::string> resume_conflicts(const TrainSettings& given, const TrainSettings& stored,
                                          const std::vector<std::string>& given_names);

}  // namespace geomloss::trainers
