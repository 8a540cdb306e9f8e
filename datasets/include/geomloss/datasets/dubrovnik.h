// Dubrovnik 6K as the Cornell distribution ships it (Li, Snavely, Huttenlocher, ECCV 2010;
// docs/formats.md, "Dubrovnik 6K"):
//
//   ROOT/list.db.txt, ROOT/list.query.txt   the database (train) and query (test) images, one a
//                                           line: "name" or "name 0 focal" (EXIF focal guess)
//   ROOT/bundle/list.orig.txt               every image of the original reconstruction
//   ROOT/bundle/bundle.orig.out             Bundler v0.3: all images, the gold-standard poses;
//                                           camera i is line i of bundle/list.orig.txt
//   ROOT/bundle/bundle.db.out               the same reconstruction with the query images and
//                                           every link to them removed (registered with it):
//                                           camera i is line i of list.db.txt
//   ROOT/db/NAME.key.gz, ROOT/query/NAME.key.gz   Lowe SIFT keys (the db ones "squeezed": only
//                                           the features with a 3-D point); photos on request
//
// The split is the distribution's: list.db.txt train (6,044 in the paper), list.query.txt
// test (800). Training labels, cameras, points and observations come from bundle.db.out
// alone, so no query image ever contributes geometry; test labels and cameras come from
// bundle.orig.out, in the same frame. Query images get no observations.
//
// bundle.db.out's cameras are named by list.db.txt (its camera count must equal that list's
// length); a bundle.db.out with one camera per line of bundle/list.orig.txt is also read (the
// query cameras must then be unregistered: all zeros). Any other count is an error naming both.
//
// With the key files present (ROOT/db, ROOT/query), every observation of bundle.db.out names
// its key ("camera key x y"): the training images' points2D become one per key, in key order,
// at the key's position (point2D index = key index, as COLMAP's point2D index is its keypoint
// index), so `geomloss localize` takes the map's descriptors straight from the key files. The
// principal point is recovered from the keys: Bundler's observations are key positions
// relative to the principal point (y up), so key + 0.5 - observation is the same (cx, cy) for
// every observation of an image; it is checked to 0.05 px (a key file of another
// reconstruction fails) and becomes the camera's principal point. Query cameras get theirs
// from their bundle.orig.out observations and the query keys. Without key files, photos give
// (w/2, h/2) as Bundler's convention, else the principal point is unknown (0, 0), observations
// centred (as the bundler importer).
//
// Bad input throws FormatError naming the file and line: a name in both lists or twice in one,
// a list name missing from bundle/list.orig.txt, a camera count matching no list, a query image
// registered in the training geometry, a key index beyond its key file, an observation off its
// key, a missing key file while others exist. Unregistered cameras are skipped and counted.
#pragma once

#include <filesystem>
#include <string>

#include "geomloss/datasets/dataset.h"

namespace geomloss::datasets {

struct DubrovnikOptions {
  // The photos' folder (names as in the lists: "db/x.jpg", "query/y.jpg"); empty: ROOT. Image
  // sizes are read from the headers of the photos found there.
  std::string images_dir;
  // Use ROOT/db and ROOT/query key files when present (false: ignore them).
  bool use_keys = true;
  int threads = 0;  // reading key files (<= 0: all cores)
};

// Reads ROOT into an ImportedScene (metadata: source_format dubrovnik, units metres, the
// paper's 10 m / 10 deg accuracy threshold, keys_dir ROOT when the key files are used).
ImportedScene read_dubrovnik(const std::filesystem::path& root, const DubrovnikOptions& options = {});

}  // namespace geomloss::datasets
