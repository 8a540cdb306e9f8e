#include "geomloss/localizer/colmap_database.h"

#include <cstring>
#include <stdexcept>

#include <sqlite3.h>

#include "geomloss/localizer/features.h"

namespace geomloss::localizer {
namespace {

// A prepared statement that finalises itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::filesystem::path& path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(path.string() + ": not a COLMAP database (" +
                               sqlite3_errmsg(db) + ")");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

// One blob row (rows, cols, data) of `table` for an image id; false when there is none.
struct Blob {
  std::int64_t rows = 0, cols = 0;
  std::vector<unsigned char> data;
};

bool read_blob(sqlite3* db, const std::filesystem::path& path, const char* table,
               std::int64_t image_id, Blob& blob) {
  const std::string sql = std::string("SELECT rows, cols, data FROM ") + table +
                          " WHERE image_id = ?";
  Statement st(db, sql.c_str(), path);
  sqlite3_bind_int64(st.get(), 1, image_id);
  if (sqlite3_step(st.get()) != SQLITE_ROW) return false;
  blob.rows = sqlite3_column_int64(st.get(), 0);
  blob.cols = sqlite3_column_int64(st.get(), 1);
  const void* data = sqlite3_column_blob(st.get(), 2);
  const int bytes = sqlite3_column_bytes(st.get(), 2);
  blob.data.assign(static_cast<const unsigned char*>(data),
                   static_cast<const unsigned char*>(data) + bytes);
  return true;
}

}  // namespace

ColmapDatabase::ColmapDatabase(const std::filesystem::path& path) : path_(path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() + ": no such database file");
  }
  if (sqlite3_open_v2(path.string().c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path.string() + ": cannot open the database (" + message + ")");
  }
  // Fails early, with the file's name, when the tables are missing.
  Statement check(db_, "SELECT image_id, name FROM images LIMIT 1", path_);
  Statement k(db_, "SELECT image_id, rows, cols, data FROM keypoints LIMIT 1", path_);
  Statement d(db_, "SELECT image_id, rows, cols, data FROM descriptors LIMIT 1", path_);
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close(db_); }

DatabaseImageFeatures ColmapDatabase::features(const std::string& image_name) const {
  const std::string where = path_.string() + ": image '" + image_name + "': ";
  std::int64_t id = 0;
  {
    Statement st(db_, "SELECT image_id FROM images WHERE name = ?", path_);
    sqlite3_bind_text(st.get(), 1, image_name.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.get()) != SQLITE_ROW) throw std::runtime_error(where + "not in the images table");
    id = sqlite3_column_int64(st.get(), 0);
  }
  DatabaseImageFeatures out;
  Blob kp, desc;
  if (!read_blob(db_, path_, "keypoints", id, kp)) throw std::runtime_error(where + "no keypoints row");
  if (!read_blob(db_, path_, "descriptors", id, desc)) throw std::runtime_error(where + "no descriptors row");
  if (kp.rows < 0 || (kp.cols != 2 && kp.cols != 4 && kp.cols != 6) ||
      kp.data.size() != static_cast<std::size_t>(kp.rows * kp.cols) * sizeof(float)) {
    throw std::runtime_error(where + "keypoints blob of " + std::to_string(kp.data.size()) +
                             " bytes, expected rows x cols x 4 with cols 2, 4 or 6 (rows " +
                             std::to_string(kp.rows) + ", cols " + std::to_string(kp.cols) + ")");
  }
  if (desc.rows != kp.rows || desc.cols != kDescriptorSize ||
      desc.data.size() != static_cast<std::size_t>(desc.rows * desc.cols)) {
    throw std::runtime_error(where + "descriptors blob of " + std::to_string(desc.data.size()) +
                             " bytes, expected " + std::to_string(kp.rows) +
                             " x 128 uint8 (rows " + std::to_string(desc.rows) + ", cols " +
                             std::to_string(desc.cols) + ")");
  }
  out.keypoints.resize(static_cast<std::size_t>(kp.rows));
  for (std::int64_t r = 0; r < kp.rows; ++r) {
    float xy[2];
    std::memcpy(xy, kp.data.data() + static_cast<std::size_t>(r * kp.cols) * sizeof(float), sizeof xy);
    out.keypoints[static_cast<std::size_t>(r)] = Eigen::Vector2d(xy[0], xy[1]);
  }
  cv::Mat bytes(static_cast<int>(desc.rows), kDescriptorSize, CV_8U, desc.data.data());
  bytes.convertTo(out.descriptors, CV_32F);
  return out;
}

}  // namespace geomloss::localizer
