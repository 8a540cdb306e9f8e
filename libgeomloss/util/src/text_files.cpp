#include "geomloss/util/text_files.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace geomloss::util {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(file.string() + ": read failed");
  return text.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error(file.string() + ": cannot write (" + tmp.string() + " could not be written)");
    }
  }
  std::error_code e;
  std::filesystem::rename(tmp, file, e);
  if (e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(file.string() + ": cannot write (" + e.message() + ")");
  }
}

}  // namespace geomloss::util
