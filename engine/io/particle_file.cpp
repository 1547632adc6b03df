#include "engine/io/particle_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/core/error.hpp"

namespace demlab {
namespace {

// The numbers of one line, its comment cut off; InputError naming the token that is not one.
std::vector<double> numbers_of(std::string line, const std::string& name, int lineno) {
  const size_t hash = line.find('#');
  if (hash != std::string::npos) line.resize(hash);
  std::istringstream is(line);
  std::vector<double> v;
  std::string tok;
  while (is >> tok) {
    try {
      size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {  // also out_of_range: 1e999 is no radius either
      input_error(name, ":", lineno, ": '", tok, "' is not a number");
    }
  }
  return v;
}

}  // namespace

template <int D>
ParticleRows<D> parse_particle_file(std::istream& in, const std::string& name) {
  ParticleRows<D> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::vector<double> v = numbers_of(line, name, lineno);
    if (v.empty()) continue;
    if (static_cast<int>(v.size()) != D + 1)
      input_error(name, ":", lineno, ": expected ", D + 1, " numbers (", D == 2 ? "x y r" : "x y z r", "), got ",
                  v.size());
    typename Dim<D>::Vec x;
    for (int c = 0; c < D; ++c) x[c] = v[c];
    if (!x.allFinite() || !(v[D] > 0.0) || !std::isfinite(v[D]))
      input_error(name, ":", lineno, ": expected finite coordinates and a radius > 0");
    rows.x.push_back(x);
    rows.r.push_back(v[D]);
  }
  if (rows.r.empty()) input_error("particle file '", name, "': no particles in it");
  return rows;
}

template <int D>
ParticleRows<D> read_particle_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) input_error("particle file '", path, "': cannot open it (missing or unreadable)");
  return parse_particle_file<D>(in, path);
}

template ParticleRows<2> parse_particle_file<2>(std::istream&, const std::string&);
template ParticleRows<3> parse_particle_file<3>(std::istream&, const std::string&);
template ParticleRows<2> read_particle_file<2>(const std::string&);
template ParticleRows<3> read_particle_file<3>(const std::string&);

}  // namespace demlab
