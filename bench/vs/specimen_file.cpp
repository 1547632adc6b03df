#include "bench/vs/specimen_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"

namespace demlab::bench {

double VsSpecimen::param(const std::string& name) const {
  for (const auto& [k, v] : params)
    if (k == name) return v;
  input_error(source, ": missing 'param ", name, "' (problem '", problem, "')");
}

void VsSpecimen::set_param(const std::string& name, double v) {
  for (auto& [k, old] : params)
    if (k == name) {
      old = v;
      return;
    }
  params.emplace_back(name, v);
}

void VsSpecimen::set_info(const std::string& name, double v) {
  for (auto& [k, old] : info)
    if (k == name) {
      old = v;
      return;
    }
  info.emplace_back(name, v);
}

void write_vs_specimen(const std::string& path, const VsSpecimen& s) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) input_error("bench --vs: cannot write the specimen file '", path, "'");
  std::fprintf(f, "# demlab bench --vs specimen: every code starts from these particles with these parameters (SI units)\n");
  std::fprintf(f, "format demlab-vs-1\nproblem %s\n", s.problem.c_str());
  for (const auto& [k, v] : s.params) std::fprintf(f, "param %s %.17g\n", k.c_str(), v);
  for (const auto& [k, v] : s.info) std::fprintf(f, "info %s %.17g\n", k.c_str(), v);
  std::fprintf(f, "particles %zu\n", s.x.size());
  for (size_t i = 0; i < s.x.size(); ++i)
    std::fprintf(f, "%.17g %.17g %.17g %.17g\n", s.x[i].x(), s.x[i].y(), s.x[i].z(), s.r[i]);
  std::fprintf(f, "bonds %zu\n", s.bonds.size());
  for (const auto& [i, j] : s.bonds) std::fprintf(f, "%d %d\n", i, j);
  const bool ok = std::fflush(f) == 0 && !std::ferror(f);
  std::fclose(f);
  if (!ok) input_error("bench --vs: writing '", path, "' failed (disk full?)");
}

VsSpecimen read_vs_specimen(const std::string& path) {
  std::ifstream in(path);
  if (!in) input_error("bench --vs: cannot read the specimen file '", path, "'");
  VsSpecimen s;
  s.source = path;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    input_error(path, ":", line_no, ": ", what, " (got '", line, "')");
  };
  auto next = [&]() -> bool {
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line[0] != '#') return true;
    }
    return false;
  };
  if (!next() || line != "format demlab-vs-1") fail("expected 'format demlab-vs-1' first");
  bool have_particles = false, have_bonds = false;
  while (next()) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "problem") {
      if (!(ls >> s.problem) || (s.problem != "packing" && s.problem != "block"))
        fail("expected 'problem packing' or 'problem block'");
    } else if (key == "param" || key == "info") {
      std::string name;
      double v;
      if (!(ls >> name >> v) || !std::isfinite(v)) fail("expected '" + key + " <name> <finite number>'");
      (key == "param" ? s.params : s.info).emplace_back(name, v);
    } else if (key == "particles") {
      long n = -1;
      if (!(ls >> n) || n < 1) fail("expected 'particles <N >= 1>'");
      s.x.reserve(n);
      s.r.reserve(n);
      for (long i = 0; i < n; ++i) {
        if (!next()) input_error(path, ": ends after ", i, " of ", n, " particle lines");
        std::istringstream ps(line);
        double x, y, z, r;
        if (!(ps >> x >> y >> z >> r) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) ||
            !(r > 0.0) || !std::isfinite(r))
          fail("expected 'x y z r' with finite numbers and r > 0");
        s.x.emplace_back(x, y, z);
        s.r.push_back(r);
      }
      have_particles = true;
    } else if (key == "bonds") {
      if (!have_particles) fail("'bonds' before 'particles'");
      long m = -1;
      if (!(ls >> m) || m < 0) fail("expected 'bonds <M >= 0>'");
      const long n = static_cast<long>(s.x.size());
      for (long k = 0; k < m; ++k) {
        if (!next()) input_error(path, ": ends after ", k, " of ", m, " bond lines");
        std::istringstream bs(line);
        long i, j;
        if (!(bs >> i >> j) || i < 0 || j <= i || j >= n)
          fail("expected 'i j' with 0 <= i < j < " + std::to_string(n));
        s.bonds.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
      have_bonds = true;
    } else {
      fail("unknown line (expected problem, param, info, particles or bonds)");
    }
  }
  if (s.problem.empty()) input_error(path, ": no 'problem' line");
  if (!have_particles) input_error(path, ": no 'particles' section");
  if (!have_bonds) input_error(path, ": no 'bonds' section (write 'bonds 0' for none)");
  return s;
}

}  // namespace demlab::bench
