#include "reports/results_table.hpp"

#include <cmath>
#include <fstream>
#include <map>

#include "engine/core/error.hpp"
#include "engine/laws/registry.hpp"
#include "study/csv_cells.hpp"

namespace demlab {
namespace {

// The per-run values a protocol block carries (study/sweep.cpp), and the packing statistics kept as meta.
const char* const kRunColumns[] = {"ok", "E_prime", "nu_prime", "E", "nu", "peak", "strain_at_peak",
                                   "elastic_limit_stress"};
const char* const kMetaColumns[] = {"porosity", "coordination", "bond_coordination"};

// The protocol labels of the table: every "<label>.ok" column, in column order.
std::vector<std::string> protocol_labels(const std::vector<std::string>& head) {
  std::vector<std::string> labels;
  for (const std::string& h : head)
    if (h.size() > 3 && h.compare(h.size() - 3, 3, ".ok") == 0) labels.push_back(h.substr(0, h.size() - 3));
  return labels;
}

TestKind test_of(const std::string& label, double strain_at_peak) {
  if (label == "compression") return TestKind::compression;
  if (label == "tension") return TestKind::tension;
  return strain_at_peak < 0 ? TestKind::compression : TestKind::tension;
}

}  // namespace

bool is_results_table(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
}

ResultsTableRuns read_results_table(const std::string& path, const ResultsTableOptions& o) {
  const std::string file = "results table '" + path + "'";
  if (o.dim != 2 && o.dim != 3) input_error(file, ": --dim = ", o.dim, ", expected 2 or 3");
  const LawSchema& schema = law_schema(o.law);
  std::ifstream in(path);
  if (!in) input_error(file, ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) input_error(file, ": empty");
  const std::vector<std::string> head = split_csv_line(line);
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < head.size(); ++k) col[head[k]] = k;
  const std::vector<std::string> labels = protocol_labels(head);
  if (labels.empty()) input_error(file, ": no '<protocol>.ok' column (expected a demlab sweep results.csv)");
  auto need = [&](const std::string& name) {
    if (!col.count(name)) input_error(file, ": no column '", name, "'");
    return col.at(name);
  };
  for (const std::string& label : labels)
    for (const char* c : kRunColumns) need(label + "." + c);
  need("specimen_seed");
  std::vector<std::string> params;
  for (const ParamSpec& p : schema.params)
    if (col.count(p.name)) params.push_back(p.name);
  const ParamSpec& knc = schema.need_role(ParamRole::normal_stiffness, "a results table's radius");
  const ParamSpec& rn = schema.need_role(ParamRole::tensile_strength, "a results table's radius");
  const bool radius_from_group = !std::isfinite(o.radius);
  if (radius_from_group && !col.count("knc_r_rn"))
    input_error(file, ": no column 'knc_r_rn' to take the particles' radius from; give it (--radius)");
  if (!radius_from_group && !(o.radius > 0)) input_error(file, ": --radius = ", o.radius, " m, expected > 0");
  need(knc.name), need(rn.name);

  ResultsTableRuns out;
  std::vector<int> read(labels.size(), 0), without(labels.size(), 0);
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const std::string where = file + " line " + std::to_string(line_no);
    if (cells.size() != head.size()) input_error(where, ": ", cells.size(), " cells, expected ", head.size());
    auto v = [&](const std::string& name) { return csv_number(cells[col.at(name)], where + " column '" + name + "'"); };
    RunProperties base;
    base.dim = o.dim;
    base.law = o.law;
    for (const std::string& p : params) base.params[p] = v(p);
    base.seed = v("specimen_seed");
    base.mean_radius = radius_from_group ? v("knc_r_rn") * v(rn.name) / v(knc.name) : o.radius;
    for (size_t k = 0; k < labels.size(); ++k) {
      const std::string& label = labels[k];
      auto f = [&](const char* name) { return v(label + "." + name); };
      if (f("ok") != 1.0) {
        ++without[k];
        continue;
      }
      RunProperties r = base;
      r.source = path + ":" + std::to_string(line_no) + " " + label;
      r.test = test_of(label, f("strain_at_peak"));
      r.E_prime = f("E_prime"), r.nu_prime = f("nu_prime"), r.E = f("E"), r.nu = f("nu");
      r.peak_stress = std::abs(f("peak"));
      r.strain_at_peak = f("strain_at_peak");
      r.elastic_limit_stress = std::abs(f("elastic_limit_stress"));
      for (const char* m : kMetaColumns)
        if (col.count(label + "." + m)) r.meta[m] = f(m);
      r.notes.push_back("read from the results table, not a run file");
      out.runs.push_back(std::move(r));
      ++read[k];
    }
  }
  for (size_t k = 0; k < labels.size(); ++k)
    out.notes.push_back(cat(file, " ", labels[k], ": ", read[k], " run(s) read, ", without[k], " row(s) without a result (",
                            labels[k], ".ok = 0)"));
  return out;
}

}  // namespace demlab
