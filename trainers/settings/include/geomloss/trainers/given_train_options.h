// Training options given over `geomloss train`'s defaults, typed by the option table, in the
// order given: an experiment plan's "train" objects (the plan's, then a method's over them),
// and the command line that hands them to a training step. The order and the text of each value
// are the experiment cache's keys, so both are made here and nowhere else: integers as integers,
// real numbers as C's %g, words as given, a flag by its name alone (and left out when false).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {

class GivenTrainOptions {
 public:
  // Sets option `name` (its long name, or settings.json's key with '_') from a value of its type
  // (true or false for a flag, a number, a word as a string), checked as the command line checks
  // it. std::invalid_argument saying what was expected: not an option that fills a setting, a
  // wrong type, a fraction for an integer, a number out of the option's range, a real number %g
  // cannot write exactly (the command line would carry another value), a word not among its
  // choices. Setting an option again keeps its place.
  void set(const std::string& name, const nlohmann::json& value);
  // Forgets `name` (a later set appends it at the end).
  void erase(const std::string& name);
  // These options, then `over`'s: a value of both takes `over`'s, in this one's place.
  GivenTrainOptions merged(const GivenTrainOptions& over) const;

  // Whether `name` was given, and whether it is a flag given as true.
  bool has(const std::string& name) const;
  bool flag(const std::string& name) const;
  // The given values over train's defaults.
  const TrainSettings& settings() const { return settings_; }
  // An option's value as command-line text (given or train's default; "" for an unset flag).
  std::string text(const std::string& name) const;
  // "--NAME VALUE ..." for every given option in order; a flag given true is "--NAME" alone.
  std::vector<std::string> args() const;
  const std::vector<std::string>& names() const { return names_; }

 private:
  TrainSettings settings_;
  std::vector<std::string> names_;  // long names, in the order first given
};

}  // namespace geomloss::trainers
