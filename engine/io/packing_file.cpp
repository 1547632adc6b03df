#include "engine/io/packing_file.hpp"

#include <cstring>
#include <filesystem>

#include "engine/core/error.hpp"
#include "engine/io/checkpoint.hpp"

namespace demlab {
namespace {

constexpr char kMagic[8] = {'D', 'E', 'M', 'L', 'A', 'B', 'P', 'K'};
constexpr uint32_t kFormat = 1;

bool same_params(const LawParams& a, const LawParams& b) {
  if (a.size() != b.size()) return false;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j)
    if (i->first != j->first || std::memcmp(&i->second, &j->second, sizeof(double)) != 0) return false;
  return true;
}

bool same_material(const Material& a, const Material& b) {
  return a.name == b.name && a.law == b.law && std::memcmp(&a.density, &b.density, sizeof(double)) == 0 &&
         same_params(a.params, b.params);
}

// Why the packing `file` (its state loaded) cannot stand for `sim`'s, or "".
template <int D>
std::string mismatch(const Simulation<D>& file, const Simulation<D>& sim) {
  const auto& fm = file.materials();
  const auto& sm = sim.materials();
  if (fm.size() != sm.size()) return "another set of materials";
  const auto& fp = file.particles();
  const auto& sp = sim.particles();
  if (fp.size() != sp.size()) return "another number of particles";
  std::vector<bool> used(fm.size(), false);
  for (int i = 0; i < fp.size(); ++i) {
    if (std::memcmp(&fp.r[i], &sp.r[i], sizeof(double)) != 0) return "other particle radii";
    used[fp.material[i]] = true;
  }
  for (size_t k = 0; k < fm.size(); ++k) {
    if (fm[k].name != sm[k].name || fm[k].law != sm[k].law) return "another material '" + fm[k].name + "'";
    if (used[k] && !same_material(fm[k], sm[k]))
      return "material '" + fm[k].name + "', which the packing was made with, has other parameters";
  }
  return "";
}

}  // namespace

template <int D>
void write_packing_file(const std::string& path, const std::string& key, const PackingReport& report,
                        const Simulation<D>& sim) {
  ByteWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.put(kFormat);
  w.str(key);
  w.put<uint64_t>(report.size());
  for (const auto& [name, value] : report) {
    w.str(name);
    w.str(value);
  }
  sim.save_state(w);
  const uint64_t sum = fnv1a(w.buffer().data(), w.size());
  w.put(sum);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (ec) input_error("packing file '", path, "': cannot make its folder: ", ec.message());
  write_file_atomic(path, w.buffer());
}

template <int D>
PackingLoad load_packing_file(const std::string& path, const std::string& key, Simulation<D>& sim) {
  PackingLoad out;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    out.why_not = "no packing file yet";
    return out;
  }
  const std::string what = "packing file '" + path + "'";
  try {
    const std::vector<uint8_t> bytes = read_whole_file(path, what);
    uint64_t sum = 0;
    if (bytes.size() < sizeof kMagic + sizeof kFormat + sizeof sum || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
      throw CheckpointError("not a demlab packing file");
    std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
    if (fnv1a(bytes.data(), bytes.size() - sizeof sum) != sum) throw CheckpointError("damaged (checksum mismatch)");
    ByteReader r(bytes.data() + sizeof kMagic, bytes.size() - sizeof kMagic - sizeof sum, what);
    if (r.get<uint32_t>() != kFormat) throw CheckpointError("another format");
    if (r.str() != key) {
      out.why_not = "made from other inputs (its key differs)";
      return out;
    }
    const uint64_t n = r.get<uint64_t>();
    PackingReport report;
    for (uint64_t k = 0; k < n; ++k) {
      std::string name = r.str();
      report[name] = r.str();
    }
    Simulation<D> loaded(1.0);
    loaded.load_state(r);
    if (std::string why = mismatch(loaded, sim); !why.empty()) {
      out.why_not = why;
      return out;
    }
    for (size_t k = 0; k < sim.materials().size(); ++k)
      if (!same_material(loaded.materials()[k], sim.materials()[k]))
        loaded.replace_unused_material(static_cast<int>(k), sim.materials()[k]);
    sim.adopt_state(std::move(loaded));
    out.loaded = true;
    out.report = std::move(report);
  } catch (const CheckpointError& e) {
    out.why_not = std::string(e.what()).rfind(what, 0) == 0 ? e.what() : what + ": " + e.what();
  } catch (const InputError& e) {
    out.why_not = what + ": " + e.what();
  }
  return out;
}

template void write_packing_file(const std::string&, const std::string&, const PackingReport&, const Simulation<2>&);
template void write_packing_file(const std::string&, const std::string&, const PackingReport&, const Simulation<3>&);
template PackingLoad load_packing_file(const std::string&, const std::string&, Simulation<2>&);
template PackingLoad load_packing_file(const std::string&, const std::string&, Simulation<3>&);

}  // namespace demlab
