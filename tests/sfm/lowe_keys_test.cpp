// Lowe's SIFT key files (.key, .key.gz): hand-written files read back field by field, Lowe's
// own layout and other layouts, gzip (one and several members), every bad-input case with its
// file and line or byte offset, a truncation sweep, and the writer read back.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/lowe_keys.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/gzip.h"

namespace geomloss::sfm {
namespace {

namespace fs = std::filesystem;
using testing::gzip_bytes;

// A descriptor of L values as Lowe's program prints it: 20 per line, each after a blank.
std::string descriptor_lines(int length, int first) {
  std::string s;
  for (int d = 0; d < length; ++d) {
    s += " " + std::to_string((first + d) % 256);
    if (d % 20 == 19 || d + 1 == length) s += "\n";
  }
  return s;
}

// Two keys of 128 values in Lowe's layout; key 0's descriptor is 0, 1, ..., 127, key 1's is
// 100, 101, ..., 227.
std::string two_keys() {
  return "2 128\n"
         "12.34 56.78 1.90 -0.123\n" + descriptor_lines(128, 0) +
         "300.00 4.50 10.25 3.141\n" + descriptor_lines(128, 100);
}

std::string error_of(const std::string& text, const LoweReadOptions& options = {}) {
  try {
    read_lowe_keys_bytes(text, "mem/a.key", options);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LoweKeys, ReadsLowesLayoutFieldByField) {
  const LoweKeyFile f = read_lowe_keys_bytes(two_keys(), "mem/a.key");
  ASSERT_EQ(f.keys.size(), 2u);
  EXPECT_EQ(f.descriptor_length, 128u);
  EXPECT_DOUBLE_EQ(f.keys[0].row, 12.34);
  EXPECT_DOUBLE_EQ(f.keys[0].col, 56.78);
  EXPECT_DOUBLE_EQ(f.keys[0].scale, 1.90);
  EXPECT_DOUBLE_EQ(f.keys[0].orientation, -0.123);
  EXPECT_DOUBLE_EQ(f.keys[1].row, 300.0);
  EXPECT_DOUBLE_EQ(f.keys[1].col, 4.5);
  // Row first in the file; the scene model's pixel is (col + 0.5, row + 0.5).
  EXPECT_DOUBLE_EQ(f.keys[0].pixel().x(), 57.28);
  EXPECT_DOUBLE_EQ(f.keys[0].pixel().y(), 12.84);
  ASSERT_EQ(f.descriptors.size(), 256u);
  EXPECT_EQ(f.descriptors[0], 0);
  EXPECT_EQ(f.descriptors[127], 127);
  EXPECT_EQ(f.descriptors[128], 100);
  EXPECT_EQ(f.descriptors[128 + 127], 227);
}

TEST(LoweKeys, AnyLayoutOfBlanksAndLineBreaksReadsTheSame) {
  const LoweKeyFile lowe = read_lowe_keys_bytes(two_keys(), "mem/a.key");
  // Everything of a key on one line, TABs, CRLF, blank lines, no final newline.
  std::string one_line = "2\t128\r\n\r\n12.34 56.78 1.90 -0.123";
  for (int d = 0; d < 128; ++d) one_line += " " + std::to_string(d);
  one_line += "\r\n300 4.5 10.25 3.141\t";
  for (int d = 0; d < 128; ++d) one_line += "\t" + std::to_string(100 + d);
  const LoweKeyFile other = read_lowe_keys_bytes(one_line, "mem/b.key");
  ASSERT_EQ(other.keys.size(), 2u);
  EXPECT_EQ(other.descriptors, lowe.descriptors);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(other.keys[k].row, lowe.keys[k].row);
    EXPECT_EQ(other.keys[k].col, lowe.keys[k].col);
    EXPECT_EQ(other.keys[k].scale, lowe.keys[k].scale);
    EXPECT_EQ(other.keys[k].orientation, lowe.keys[k].orientation);
  }
}

TEST(LoweKeys, PositionsOnlyChecksButDropsTheDescriptors) {
  LoweReadOptions o;
  o.descriptors = false;
  const LoweKeyFile f = read_lowe_keys_bytes(two_keys(), "mem/a.key", o);
  EXPECT_EQ(f.keys.size(), 2u);
  EXPECT_TRUE(f.descriptors.empty());
  std::string bad = two_keys();
  bad.replace(bad.rfind(" 227"), 4, " 256");
  EXPECT_NE(error_of(bad, o).find("an integer 0 to 255"), std::string::npos) << error_of(bad, o);
}

TEST(LoweKeys, GzipIsRecognisedByItsMagicBytes) {
  const LoweKeyFile plain = read_lowe_keys_bytes(two_keys(), "mem/a.key");
  const LoweKeyFile gz = read_lowe_keys_bytes(gzip_bytes(two_keys()), "mem/a.key.gz");
  EXPECT_EQ(gz.descriptors, plain.descriptors);
  EXPECT_EQ(gz.keys[1].row, 300.0);
  // Two members (`cat a.gz b.gz`): one text.
  const std::string text = two_keys();
  const std::string split = gzip_bytes(text.substr(0, 100)) + gzip_bytes(text.substr(100));
  EXPECT_EQ(read_lowe_keys_bytes(split, "mem/c.key.gz").descriptors, plain.descriptors);
  // Not by the name: plain text called .gz is read as text.
  EXPECT_EQ(read_lowe_keys_bytes(text, "mem/d.key.gz").keys.size(), 2u);
}

TEST(LoweKeys, BrokenGzipNamesTheByteOffset) {
  const std::string gz = gzip_bytes(two_keys());
  try {
    read_lowe_keys_bytes(gz.substr(0, gz.size() / 2), "mem/a.key.gz");
    FAIL() << "a truncated gzip file was read";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.path(), "mem/a.key.gz");
    EXPECT_EQ(e.where(), FormatError::Where::kByteOffset);
    EXPECT_EQ(e.position(), gz.size() / 2);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::string corrupt = gz;
  for (std::size_t i = 12; i < 40 && i < corrupt.size(); ++i) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5A);
  try {
    read_lowe_keys_bytes(corrupt, "mem/b.key.gz");
    FAIL() << "corrupt gzip data was read";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.where(), FormatError::Where::kByteOffset);
    EXPECT_NE(std::string(e.what()).find("gzip"), std::string::npos) << e.what();
  }
  // A bomb: more text than allowed.
  LoweReadOptions small;
  small.max_text_bytes = 500;
  EXPECT_NE(error_of(gz, small).find("passes 500 bytes"), std::string::npos) << error_of(gz, small);
}

TEST(LoweKeys, BadTextNamesTheLineAndWhatWasExpected) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"", "line 1: expected the header 'N L'"},
      {"x 128\n", "line 1: expected the number of keys N"},
      {"1\n", "expected the descriptor length L"},
      {"1 0\n1 2 3 4\n", "line 1: expected the descriptor length L"},
      {"1 5000\n", "line 1: expected the descriptor length L"},
      {"1000 2\n1 2 3 4 5 6\n", "line 1: 1000 keys of 2 values need at least 12 bytes each"},
      {"1 2\n1 2 3          \n", "line 3: expected the orientation of key 0 (0-based) of 1, but the file ends"},
      {"1 2\n1 y 3 4\n5 6\n", "line 2: key 0 (0-based): expected the col (a finite number), got 'y'"},
      {"1 2\n1 2 nan 4\n5 6\n", "expected the scale (a finite number), got 'nan'"},
      {"1 2\n1 2 0 4\n5 6\n", "line 2: key 0 (0-based): expected a positive scale, got 0"},
      {"1 2\n1 2 3 4\n5\n\n\n", "line 6: expected descriptor value 2 of 2 of key 0 (0-based), but the file ends"},
      {"1 2\n1 2 3 4\n5 256\n", "line 3: key 0 (0-based): expected descriptor value 2 of 2 (an integer 0 to 255)"},
      {"1 2\n1 2 3 4\n5 -1\n", "got '-1'"},
      {"1 2\n1 2 3 4\n5 6\n7\n", "line 4: expected the end of the file after 1 keys"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find("mem/a.key: "), std::string::npos) << e;
    EXPECT_NE(e.find(c.expected), std::string::npos) << "input:\n" << c.text << "\nerror: " << e;
  }
}

TEST(LoweKeys, EveryTruncationIsAnError) {
  // Cutting Lowe's layout anywhere before its last value fails; a cut inside the last value
  // leaves a shorter number ("22" of "227"), a cut after it only trailing blanks.
  const std::string text = two_keys();
  const std::size_t last_end = text.find_last_not_of(" \n") + 1;
  const std::size_t last_start = text.find_last_of(" \n", last_end - 1) + 1;
  for (std::size_t n = 0; n < text.size(); ++n) {
    const std::string cut = text.substr(0, n);
    if (n > last_start) {
      const LoweKeyFile f = read_lowe_keys_bytes(cut, "mem/a.key");
      EXPECT_EQ(f.descriptors.back(), std::stoi(text.substr(last_start, n - last_start))) << n;
      continue;
    }
    EXPECT_THROW(read_lowe_keys_bytes(cut, "mem/a.key"), FormatError) << "cut at " << n;
  }
}

TEST(LoweKeys, FormatWritesLowesLayoutThatReadsBack) {
  LoweKeyFile f;
  f.keys = {{1.234, 5.678, 2.5, -1.5}, {100, 200, 3, 0.25}};
  for (int k = 0; k < 2; ++k) {
    for (int d = 0; d < 128; ++d) f.descriptors.push_back(static_cast<std::uint8_t>(k * 50 + d));
  }
  const std::string text = format_lowe_keys(f);
  // The header, the first key's line and its first descriptor line, exactly.
  const std::string start = "2 128\n1.23 5.68 2.50 -1.500\n 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19\n 20 ";
  EXPECT_EQ(text.substr(0, start.size()), start);
  const LoweKeyFile back = read_lowe_keys_bytes(text, "mem/w.key");
  EXPECT_EQ(back.descriptors, f.descriptors);
  EXPECT_DOUBLE_EQ(back.keys[0].row, 1.23);
  EXPECT_DOUBLE_EQ(back.keys[1].col, 200);
  const LoweKeyFile exact = read_lowe_keys_bytes(format_lowe_keys(f, 6), "mem/w.key");
  EXPECT_DOUBLE_EQ(exact.keys[0].col, 5.678);
  f.descriptors.pop_back();
  EXPECT_THROW(format_lowe_keys(f), std::invalid_argument);
}

TEST(LoweKeys, FilesAndTheirNames) {
  testing::TempDir dir("lowe_keys");
  testing::write_file(dir.path() / "db" / "a.key.gz", gzip_bytes(two_keys()));
  testing::write_file(dir.path() / "query" / "b.key", two_keys());
  EXPECT_EQ(find_lowe_key_file(dir.path(), "db/a.jpg"), dir.path() / "db" / "a.key.gz");
  EXPECT_EQ(find_lowe_key_file(dir.path(), "query/b.jpg"), dir.path() / "query" / "b.key");
  EXPECT_EQ(find_lowe_key_file(dir.path(), "query/c.jpg"), std::nullopt);
  EXPECT_EQ(read_lowe_keys(dir.path() / "db" / "a.key.gz").keys.size(), 2u);
  try {
    read_lowe_keys(dir.path() / "nope.key");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.key: no such key file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geomloss::sfm
