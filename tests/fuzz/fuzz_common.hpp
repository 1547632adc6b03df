#pragma once
// Shared by the libFuzzer entry points (tests/fuzz/fuzz_*.cpp). The contract
// is the one the malformed-input corpus tests hold the parsers to: any input
// either parses or ends in an InputError. A crash, a sanitizer report, a
// hang or any other exception is a finding; other exceptions abort so that
// libFuzzer stops and saves the input (crash-<sha1>).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "engine/core/error.hpp"

namespace demlab::fuzz {

// A scratch folder of this process, created once (libFuzzer's -jobs/-fork
// children get their own).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("DEMLAB_FUZZ_TMP");
    const std::filesystem::path d = std::filesystem::path(base && *base ? base : "/tmp") /
                                    ("demlab_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& p, const uint8_t* data, size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// Runs parse(); InputError is the expected refusal, anything else aborts.
template <class F>
void expect_parse_or_input_error(const char* what, F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s instead of InputError: %s\n", what, typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: a non-std exception instead of InputError\n", what);
    std::abort();
  }
}

}  // namespace demlab::fuzz
