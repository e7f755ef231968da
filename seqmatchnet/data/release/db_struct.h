#pragma once
// The authors' dataset description files (".db" in the SeqNet / SeqMatchNet release): MATLAB 5
// MAT-files holding one struct `dbStruct`, as written by pytorch-NetVlad's tooling.
//
// The fields read, and what the released files store in them (other fields, like Nordland's
// gpsDb / gpsQ, are ignored):
//   whichSet             char    "train" | "val" | "test" (MSLS: the role the city had for the authors)
//   dataset              char    e.g. "nordland", "oxford-v1.0_2015-03-17-11-08-44-2014-12-16-18-44-24"
//   dbImageFns           cell    [numImages, 1] of char rows: reference image names
//   qImageFns            cell    [numQueries, 1] of char rows: query image names
//   numImages            int64 or double scalar
//   numQueries           int64 or double scalar
//   posDistThr           scalar: localisation radius (frames or metres)
//   posDistSqThr         scalar: its square
//   nonTrivPosDistSqThr  scalar: squared radius of the non-trivial training positives
//   utmDb                [dims, numImages]: positions (Nordland: int64 frame index, 1 row;
//                        Oxford: northing, easting; MSLS: easting, northing; metres)
//   utmQ                 [dims, numQueries]
// Name lists may also be char matrices (one name per row, blank padded); numbers may be any
// numeric class.

#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

struct DbStruct {
  std::string path;  // the file it was read from, for messages
  std::string which_set;
  std::string dataset;
  std::vector<std::string> db_image_fns;  // reference image names, in the struct's order
  std::vector<std::string> q_image_fns;   // query image names
  int64_t num_images = 0;
  int64_t num_queries = 0;
  double pos_dist_thr = 0;
  double pos_dist_sq_thr = 0;
  double non_triv_pos_dist_sq_thr = 0;
  Matrix<double> utm_db;  // [numImages, dims]: one row per reference image (the file's transpose)
  Matrix<double> utm_q;   // [numQueries, dims]
};

// Reads `path`. Throws UserError with one line naming the file and what was expected:
//   "x.db: file not found"
//   "x.db: not a MATLAB MAT-file (expected the authors' .db struct file)"
//   "x.db: no variable 'dbStruct' (expected the authors' .db struct file)"
//   "x.db: dbStruct has no field 'utmQ'"
//   "x.db: dbStruct.utmDb is [2, 10], expected [dims, numImages] = [1..3, 953]"
//   "x.db: dbStruct.dbImageFns has 10 names, expected numImages = 953"
DbStruct read_db_struct(const std::string& path);

}  // namespace seqmatchnet
