#pragma once
// Helpers shared by the tests that run the demlab binary or hand it damaged
// files: a shell command's exit status and output, a small run file, and a
// copy of a file with random bytes flipped.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/run_file.hpp"

namespace demlab::test {

// Runs a shell command, its output left where it goes; returns its exit status (-1: it did not exit).
inline int exit_status(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs a shell command; returns its exit status and what it printed (stdout + stderr).
inline std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Writes a small complete run file (a synthetic protocol, 200 rows of two
// series) to `path` and returns its bytes.
inline std::string small_run_file(const std::filesystem::path& path) {
  RunRecord rec;
  rec.text["status"] = "complete";
  rec.text["protocol"] = "synthetic";
  rec.number["seed"] = 1;
  for (int i = 0; i < 200; ++i) rec.add_row({{"time", i * 1e-3}, {"stress_axial", -1e6 * i}});
  write_run_file(path.string(), rec);
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A CSV text (no quoting, as demlab writes its tables) as rows of cells.
inline std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    std::string c;
    while (std::getline(l, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// `bytes` with `count` bytes at random places set to random values.
inline std::string flip_bytes(std::string bytes, std::mt19937_64& rng, int count = 8) {
  for (int n = 0; n < count; ++n) bytes[rng() % bytes.size()] = static_cast<char>(rng() % 256);
  return bytes;
}

}  // namespace demlab::test
