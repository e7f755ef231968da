#pragma once
// MAP/report.html: a map bundle on one page (report/html_page.h): what it holds, where it came
// from, and for each calibrated search mode the threshold, the precision and recall it gave, and
// the calibration drive's precision-recall curve.

#include <string>

#include "seqmatchnet/localize/map_manifest.h"

namespace seqmatchnet {

// Writes the page of `manifest` to `path` atomically; the curve's PNG is drawn in `scratch_dir`
// and removed once embedded.
void write_map_report(const std::string& path, const MapManifest& manifest, const std::string& scratch_dir);

}  // namespace seqmatchnet
