// Whole small files as text: read at once, written atomically (a temporary beside the file, then
// a rename, so a reader or a kill never sees half a file). Errors name the file.
#pragma once

#include <filesystem>
#include <string>

namespace geomloss::util {

// The file's bytes; std::runtime_error "FILE: cannot open (missing or unreadable)" or "FILE: read
// failed" otherwise.
std::string read_text(const std::filesystem::path& file);

// Replaces FILE with `text` (FILE.tmp written, flushed, then renamed over it); std::runtime_error
// naming the file when it cannot be written (the temporary is removed).
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace geomloss::util
