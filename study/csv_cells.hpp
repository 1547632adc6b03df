#pragma once
// The cells of a sweep's results.csv (study/sweep.cpp writes it): plain
// comma-separated numbers, NaN written as printf writes it ("nan", "-nan").
// Read back by --resume-from and by the relation table.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.hpp"

namespace demlab {

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string c;
  while (std::getline(in, c, ',')) cells.push_back(c);
  return cells;
}

// The number in a cell, or InputError naming `where` and the cell.
inline double csv_number(const std::string& s, const std::string& where) {
  if (s == "nan") return NAN;
  if (s == "-nan") return -NAN;  // kept: a table read and written again stays the same text
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  input_error(where, ": '", s, "' is not a number");
}

}  // namespace demlab
