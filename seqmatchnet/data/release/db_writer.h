#pragma once
// The authors' release files for a route of our own: the `.db` struct file that
// data/release/db_struct.h reads (and pytorch-NetVlad's tooling reads with scipy), made from two
// traversal folders (traversal_folder.h), and the image-name and sequence-bound lists beside it.
//
//   TraversalFolder r = read_traversal_folder("drive1/"), q = read_traversal_folder("drive2/");
//   write_db_struct("structFiles/myroute_test_d-25_d2-10.db", make_db_struct(r, q, "test", "myroute", 25, 10));
//   write_release_side_files("structFiles", "myroute", r, q);
//
// Positions go in as MSLS's do: utmDb / utmQ rows easting, northing (metres).

#include <string>

#include "seqmatchnet/data/release/db_struct.h"
#include "seqmatchnet/data/route/traversal_folder.h"

namespace seqmatchnet {

// Writes `db` as a MATLAB 5 MAT-file holding one 1x1 struct `dbStruct`, its fields as
// pytorch-NetVlad's files have them: whichSet, dataset (char rows), dbImageFns, qImageFns (cell
// [N, 1] of char rows), numImages, numQueries, posDistThr, posDistSqThr, nonTrivPosDistSqThr
// (double scalars), utmDb, utmQ ([dims, N] double). Text is written as miUTF8 when it is
// they are ASCII, else as UTF-16 (miUTF16, which scipy.io.loadmat decodes; a non-ASCII name in
// plain miUINT16 comes back garbled from scipy). `db.path` is ignored. The file is written
// to a temporary name beside `path` and renamed (common/atomic_file.h): never half-written.
// UserError: "x.db: cannot write: <reason>", "x.db: dbStruct.qImageFns{3} is not UTF-8 text
// (or holds a character beyond U+FFFF)", "x.db: dbStruct.utmQ has 3 rows for 4 query names".
void write_db_struct(const std::string& path, const DbStruct& db);

// The struct of a reference (database) and a query traversal of one route: image names from
// images.txt, positions from positions.npy, posDistThr = eval_radius (metres: a query is
// localised when a match is within it, the authors use 25), posDistSqThr its square, and
// nonTrivPosDistSqThr = positive_radius^2 (training positives, the authors use 10).
// UserError:
//   "q/: UTM zone 33N, expected 32N like r/ (the two traversals of one route must share coordinates)"
//   "q/: x, y metres without projection, expected UTM zone 32N like r/ (...)" (and the converse)
// (a folder is named by its dir as given, with a trailing /)
//   "eval_radius is -1, expected a radius > 0 in metres" (positive_radius alike)
// and read_traversal_folder's errors (the folders are read again: they may have changed).
DbStruct make_db_struct(const TraversalFolder& reference, const TraversalFolder& query, const std::string& which_set,
                        const std::string& dataset, double eval_radius = 25, double positive_radius = 10);

// The lists the release keeps beside its struct files, as for MSLS:
//   OUT/imageNamesFiles/<dataset>_database_imageNames.txt, ..._query_imageNames.txt
//       one image name per line (images.txt's lines)
//   OUT/seqBoundsFiles/<dataset>_database_seqBounds.txt, ..._query_seqBounds.txt
//       "start end" per frame, end exclusive
// The folders are created when missing; each file is written atomically. UserError for a folder
// that cannot be created and the writers' and readers' errors.
void write_release_side_files(const std::string& out_dir, const std::string& dataset, const TraversalFolder& reference,
                              const TraversalFolder& query);

}  // namespace seqmatchnet
