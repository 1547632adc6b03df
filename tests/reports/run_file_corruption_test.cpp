// Random damage to run files (issue 20): byte flips, truncations and zeroed
// blocks at random offsets, over a 2D and a 3D uniaxial run and a cutting run
// shaped like the shipped protocols' (tests/support/small_runs.hpp). Each
// damaged copy must either be refused with "damaged run file 'FILE': ..." (an
// InputError, which `demlab report` turns into exit 2) or read back exactly
// as the undamaged file (a change in unused bytes), so that the report's
// extraction gives the same properties. No crash, no hang, no other
// exception, and no copy read with a value changed.
//
// In process, for speed: read_run_file and extract on each copy, written to
// a fresh name in a scratch folder (libhdf5 keeps a list of the files it
// failed to close, by name). Fixed seed and count (20 and 10,000, in CI, in
// about 10 s); DEMLAB_CORRUPTION_SEED and DEMLAB_CORRUPTIONS override them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "engine/core/error.hpp"
#include "engine/io/run_file.hpp"
#include "reports/extract.hpp"
#include "tests/support/small_runs.hpp"

namespace demlab {
namespace {

namespace fs = std::filesystem;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_values(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

// "" when the two records hold the same content bit for bit, else what differs.
std::string difference(const RunRecord& a, const RunRecord& b) {
  if (a.text != b.text) return "text attributes";
  if (a.number.size() != b.number.size()) return "number of numeric attributes";
  for (auto i = a.number.begin(), j = b.number.begin(); i != a.number.end(); ++i, ++j)
    if (i->first != j->first || !same_bits(i->second, j->second)) return "numeric attribute " + i->first;
  if (a.series_order != b.series_order) return "series_order";
  for (const auto& [name, col] : a.series)
    if (a.series_unit(name) != b.series_unit(name)) return "unit of series " + name;
  for (const auto& [key, value] : a.number)
    if (a.attr_unit(key) != b.attr_unit(key)) return "unit of " + key;
  if (a.series.size() != b.series.size()) return "number of series";
  for (const auto& [name, col] : a.series)
    if (!b.series.count(name) || !same_values(col, b.series.at(name))) return "series " + name;
  if (a.snapshots.size() != b.snapshots.size()) return "number of snapshots";
  for (std::size_t k = 0; k < a.snapshots.size(); ++k) {
    const Snapshot &s = a.snapshots[k], &t = b.snapshots[k];
    if (s.dim != t.dim || s.step != t.step || !same_bits(s.time, t.time) || !same_values(s.x, t.x) ||
        !same_values(s.r, t.r) || !same_values(s.v, t.v) || s.fields.size() != t.fields.size() ||
        s.broken.size() != t.broken.size() ||
        !std::equal(s.broken.begin(), s.broken.end(), t.broken.begin(), [](const SnapshotBond& x, const SnapshotBond& y) {
          return x.i == y.i && x.j == y.j && x.mode == y.mode && x.step == y.step;
        }))
      return "snapshot " + std::to_string(k);
    for (const auto& [name, f] : s.fields)
      if (!t.fields.count(name) || !same_values(f, t.fields.at(name))) return "snapshot field " + name;
  }
  return {};
}

bool same_properties(const RunProperties& a, const RunProperties& b) {
  return same_bits(a.E_prime, b.E_prime) && same_bits(a.nu_prime, b.nu_prime) && same_bits(a.E, b.E) &&
         same_bits(a.nu, b.nu) && same_bits(a.peak_stress, b.peak_stress) &&
         same_bits(a.strain_at_peak, b.strain_at_peak) && a.has_elastic_limit == b.has_elastic_limit &&
         same_bits(a.elastic_limit_stress, b.elastic_limit_stress) && a.params == b.params && a.dim == b.dim;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

enum class Damage { flip, truncate, zero_block };

std::string damage(const std::string& good, Damage kind, std::mt19937_64& rng) {
  std::string b = good;
  switch (kind) {
    case Damage::flip: {
      const int n = 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < n; ++i) b[rng() % b.size()] ^= static_cast<char>(1 + rng() % 255);
      break;
    }
    case Damage::truncate:
      b.resize(rng() % b.size());
      break;
    case Damage::zero_block: {
      const std::size_t at = rng() % b.size();
      const std::size_t len = std::min<std::size_t>(1 + rng() % 512, b.size() - at);
      bool changes = false;
      for (std::size_t i = at; i < at + len; ++i) changes = changes || b[i] != 0;
      if (!changes) b[at] = 1;  // a block already zero would be no damage; make it some
      std::memset(b.data() + at, 0, len);
      if (!changes) b[at] = 0, b[(at + len) % b.size()] ^= 1;
      break;
    }
  }
  return b;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

TEST(RunFileCorruption, EveryDamagedCopyIsRefusedOrReadsIdentically) {
  const fs::path dir = fs::temp_directory_path() / ("demlab_corrupt_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  struct Original {
    std::string name, bytes;
    RunRecord record;
    bool uniaxial;
    RunProperties props;
  };
  std::vector<Original> originals;
  for (auto& [name, rec] : test::small_runs()) {
    const fs::path p = dir / (name + ".h5");
    write_run_file(p.string(), rec);
    Original o{name, read_bytes(p), read_run_file(p.string()), name != "cutting_2d", {}};
    ASSERT_EQ(difference(o.record, rec), "") << name << ": does not round-trip";
    if (o.uniaxial) o.props = extract(o.record);
    std::printf("%s: %zu bytes\n", name.c_str(), o.bytes.size());
    originals.push_back(std::move(o));
  }

  const int count = env_int("DEMLAB_CORRUPTIONS", 10000);
  const int seed = env_int("DEMLAB_CORRUPTION_SEED", 20);
  std::mt19937_64 rng(static_cast<unsigned>(seed));
  int refused = 0, identical = 0, wrong = 0, other = 0, no_change = 0, by_digest = 0;
  double slowest = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < count; ++k) {
    const Original& o = originals[static_cast<std::size_t>(k) % originals.size()];
    const auto kind = static_cast<Damage>((k / originals.size()) % 3);
    const std::string bad = damage(o.bytes, kind, rng);
    if (bad == o.bytes) {  // e.g. a flip back: nothing to test
      ++no_change;
      continue;
    }
    const fs::path f = dir / ("c" + std::to_string(k) + "_" + o.name + ".h5");
    std::ofstream(f, std::ios::binary) << bad;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const RunRecord r = read_run_file(f.string());
      const std::string diff = difference(r, o.record);
      bool same = diff.empty();
      if (same && o.uniaxial) same = same_properties(extract(r), o.props);
      if (same) {
        ++identical;
      } else {
        ++wrong;
        ADD_FAILURE() << f.filename() << " (" << static_cast<int>(kind) << "): read with a different " << diff;
      }
    } catch (const InputError& e) {
      ++refused;
      by_digest += std::string(e.what()).find("content_digest") != std::string::npos;
      const std::string want = "damaged run file '" + f.string() + "': ";
      if (std::string(e.what()).rfind(want, 0) != 0) {
        ++other;
        ADD_FAILURE() << f.filename() << ": refused without saying it is damaged: " << e.what();
      }
    } catch (const std::exception& e) {
      ++other;
      ADD_FAILURE() << f.filename() << ": " << typeid(e).name() << " instead of InputError: " << e.what();
    }
    slowest = std::max(slowest, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::error_code ec;
    fs::remove(f, ec);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("run-file corruption: %d copies (seed %d): %d refused as damaged, %d read identically, %d read wrong, "
              "%d other errors, %d unchanged by the damage; %d of the refusals by the content digest alone; %.1f s, "
              "slowest copy %.3f s\n",
              count, seed, refused, identical, wrong, other, no_change, by_digest, seconds, slowest);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(other, 0);
  EXPECT_GT(refused, count / 2);
  EXPECT_LT(slowest, 5.0) << "a damaged copy took " << slowest << " s: a reader that loops?";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demlab
