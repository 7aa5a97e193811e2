#pragma once
// Scattered samples for the points builder: positions with one scalar each.
//   CSV  `x,y,z,value` per line, commas between columns (blanks around them allowed), an
//        optional header line (a first line that is not four numbers) naming the columns;
//        '#' starts a comment; blank lines are skipped.
//   PLY  a vertex element with x, y, z and the scalar property named (default: the first
//        scalar property other than x, y, z).
// InputError naming file:line (CSV) or the property (PLY) on malformed input.
#include <string>
#include <vector>

namespace photic {

struct PointSamples {
  std::vector<double> positions;  // 3 per sample
  std::vector<double> values;     // 1 per sample
  std::string valueName = "value";
  size_t count() const { return values.size(); }
};

// By extension: .csv (or .txt) and .ply.
PointSamples readPointSamples(const std::string& path, const std::string& property = "");

}  // namespace photic
