#include "engine/io/run_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

std::string number_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string heading(const std::string& name, const std::string& unit) {
  return csv_cell(unit.empty() ? name : name + " [" + unit + "]");
}

// Writes text to path, or throws naming the file and the reason.
void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (out) out << text;
  if (!out || (out.close(), !out))
    input_error("'", path, "': cannot write: ", errno ? std::strerror(errno) : "output error");
}

}  // namespace

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void write_series_csv(const RunRecord& run, const std::string& path) {
  std::string text;
  for (std::size_t c = 0; c < run.series_order.size(); ++c)
    text += (c ? "," : "") + heading(run.series_order[c], run.series_unit(run.series_order[c]));
  text += "\n";
  const std::size_t rows = run.rows();
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < run.series_order.size(); ++c) {
      const auto& col = run.series.at(run.series_order[c]);
      text += (c ? "," : "") + number_text(i < col.size() ? col[i] : NAN);
    }
    text += "\n";
  }
  write_text(path, text);
}

void write_meta_csv(const RunRecord& run, const std::string& path) {
  std::map<std::string, std::string> rows;  // key → "value,unit", so numbers and texts come in one name order
  for (const auto& [key, value] : run.number) rows[key] = number_text(value) + "," + csv_cell(run.attr_unit(key));
  for (const auto& [key, value] : run.text) rows[key] = csv_cell(value) + ",";
  std::string text = "key,value,unit\n";
  for (const auto& [key, rest] : rows) text += csv_cell(key) + "," + rest + "\n";
  write_text(path, text);
}

}  // namespace demlab
