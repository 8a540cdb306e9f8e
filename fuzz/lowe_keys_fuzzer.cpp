// Lowe SIFT key files (lowe_keys.h): the input is a .key or .key.gz file (gzip is recognised by
// its magic bytes), read with and without the descriptors; the text of a gzip input is capped
// at 16 MiB so a compression bomb is a FormatError, not an out-of-memory report. The two reads
// must agree on the keys (or both throw).
#include <cstdint>
#include <cstdlib>

#include "fuzz_common.h"
#include "geomloss/sfm/lowe_keys.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geomloss;
  sfm::LoweReadOptions with, without;
  with.max_text_bytes = without.max_text_bytes = std::uint64_t{16} << 20;
  without.descriptors = false;
  const std::string_view bytes = fuzz::as_view(data, size);
  bool ok_with = false, ok_without = false;
  std::size_t keys_with = 0, keys_without = 0;
  try {
    const sfm::LoweKeyFile f = sfm::read_lowe_keys_bytes(bytes, "a.key.gz", with);
    if (f.descriptors.size() != f.keys.size() * f.descriptor_length) std::abort();
    keys_with = f.keys.size();
    ok_with = true;
  } catch (const sfm::FormatError&) {
  }
  try {
    keys_without = sfm::read_lowe_keys_bytes(bytes, "a.key.gz", without).keys.size();
    ok_without = true;
  } catch (const sfm::FormatError&) {
  }
  if (ok_with != ok_without || keys_with != keys_without) std::abort();
  return 0;
}
