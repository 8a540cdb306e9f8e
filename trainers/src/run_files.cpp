#include "run_files.h"

#include <stdexcept>

#include "geomloss/util/text_files.h"

namespace geomloss::trainers::detail {

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(file.string() + ": not valid JSON (" + e.what() + ")");
  }
}

void write_json_file(const std::filesystem::path& file, const nlohmann::json& j) {
  util::write_text(file, j.dump(2) + "\n");
}

JsonlLog::JsonlLog(std::filesystem::path file, std::int64_t keep_through) : file_(std::move(file)) {
  if (keep_through >= 0 && std::filesystem::exists(file_)) {
    std::ifstream in(file_);
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty()) continue;
      nlohmann::json e;
      try {
        e = nlohmann::json::parse(line);
      } catch (const nlohmann::json::parse_error&) {
        // A line torn by a kill mid-write: only the last line can be, and it is after the
        // checkpoint (the log is flushed before each checkpoint), so it is dropped.
        continue;
      }
      if (e.value("iteration", std::int64_t{0}) <= keep_through) entries_.push_back(std::move(e));
    }
  }
  out_.open(file_, std::ios::trunc);
  if (!out_) throw std::runtime_error(file_.string() + ": cannot write");
  for (const auto& e : entries_) out_ << e.dump() << "\n";
  out_.flush();
}

void JsonlLog::append(const nlohmann::json& entry) {
  out_ << entry.dump() << "\n";
  out_.flush();
  if (!out_) throw std::runtime_error(file_.string() + ": cannot write");
  entries_.push_back(entry);
}

std::vector<nlohmann::json> JsonlLog::entries_of_stage(const std::string& stage, std::int64_t after_iteration) const {
  std::vector<nlohmann::json> out;
  for (const auto& e : entries_) {
    if (e.value("iteration", std::int64_t{0}) <= after_iteration) continue;
    if (e.contains("stage") && e["stage"] != stage) continue;
    out.push_back(e);
  }
  return out;
}

}  // namespace geomloss::trainers::detail
