// COLMAP 3.8 sparse models: cameras, images and points3D as text (.txt) or little-endian
// binary (.bin). Layouts and error behaviour: docs/formats.md.
//
// Readers take a stream and the path used in messages, and replace their part of `scene`
// (scene.cameras / images / points3D and the matching scene.source entry). Each checks its
// own file (syntax, finite values, known camera models and their parameter counts, unique
// ids, counts against the bytes left); the checks across files are check_consistency()
// (scene.h), which read_colmap_model() runs. Bad input throws FormatError.
//
// Writers sort ids (IdOrder::kSorted, the default), so their output depends only on the
// content. Numbers in text files are written as COLMAP writes them ("%.17g").
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "geomloss/sfm/scene.h"

namespace geomloss::sfm {

enum class ColmapFormat { kText, kBinary };

// The order in which writers emit records.
enum class IdOrder {
  kSorted,  // ascending ids: byte-stable, the default
  kAsRead,  // the order of the file the records were read from (scene.source); records
            // not read from a file follow in ascending order. Reproduces the file read.
  kColmap,  // the order COLMAP 3.8 writes after reading that file: it keeps records in a
            // std::unordered_map filled in file order, and writes in its iteration order.
            // Emulated with this build's std::unordered_map, so it matches a COLMAP built
            // on the same standard library (libstdc++, as Debian's colmap is).
};

struct WriteOptions {
  IdOrder order = IdOrder::kSorted;
};

// ---- text ----
void read_colmap_cameras_text(std::istream& in, const std::string& path, Scene& scene);
void read_colmap_images_text(std::istream& in, const std::string& path, Scene& scene);
void read_colmap_points3D_text(std::istream& in, const std::string& path, Scene& scene);

// ---- binary ----
void read_colmap_cameras_binary(std::istream& in, const std::string& path, Scene& scene);
void read_colmap_images_binary(std::istream& in, const std::string& path, Scene& scene);
void read_colmap_points3D_binary(std::istream& in, const std::string& path, Scene& scene);

// All three parts from streams, then check_consistency(). Paths for messages are
// folder/cameras.txt etc. (.bin for kBinary).
Scene read_colmap(ColmapFormat format, std::istream& cameras, std::istream& images,
                  std::istream& points3D, const std::string& folder = ".");

// ---- model folders ----
// kBinary when cameras.bin, images.bin and points3D.bin all exist (COLMAP's preference),
// else kText when the three .txt files exist, else std::nullopt.
std::optional<ColmapFormat> detect_colmap_format(const std::filesystem::path& folder);
// Reads the folder (format detected; FormatError naming the folder when neither set is
// complete) and runs check_consistency().
Scene read_colmap_model(const std::filesystem::path& folder);
Scene read_colmap_model(const std::filesystem::path& folder, ColmapFormat format);

// ---- writers ----
// Throw std::invalid_argument for content the format cannot hold (a parameter count that
// does not match the model, a non-finite number, an image name that is empty or holds a
// blank or line break (text) or a '\0' (binary)); std::runtime_error when the stream fails.
void write_colmap_cameras_text(const Scene& scene, std::ostream& out, const std::string& path,
                               const WriteOptions& options = {});
void write_colmap_images_text(const Scene& scene, std::ostream& out, const std::string& path,
                              const WriteOptions& options = {});
void write_colmap_points3D_text(const Scene& scene, std::ostream& out, const std::string& path,
                                const WriteOptions& options = {});
void write_colmap_cameras_binary(const Scene& scene, std::ostream& out, const std::string& path,
                                 const WriteOptions& options = {});
void write_colmap_images_binary(const Scene& scene, std::ostream& out, const std::string& path,
                                const WriteOptions& options = {});
void write_colmap_points3D_binary(const Scene& scene, std::ostream& out,
                                  const std::string& path, const WriteOptions& options = {});

// Writes cameras, images and points3D (.txt or .bin) into folder, creating it if needed.
void write_colmap_model(const Scene& scene, const std::filesystem::path& folder,
                        ColmapFormat format, const WriteOptions& options = {});

// The iteration order of a std::unordered_map<uint64_t, ...> into which `insertion_order`
// was inserted one by one (the basis of IdOrder::kColmap).
std::vector<std::uint64_t> unordered_map_iteration_order(
    const std::vector<std::uint64_t>& insertion_order);

}  // namespace geomloss::sfm
