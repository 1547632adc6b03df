#include "engine/core/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#ifndef DEMLAB_SOURCE_DIR
#define DEMLAB_SOURCE_DIR "."
#endif

namespace demlab {
namespace {

namespace fs = std::filesystem;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

std::string installed_data_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path share = exe.parent_path().parent_path() / "share" / "demlab";
  return fs::is_regular_file(share / "lua" / "demlab" / "lab.lua", ec) ? share.string() : "";
}

}  // namespace

std::string data_dir() {
  static const std::string installed = installed_data_dir();
  return env_or("DEMLAB_DATA_DIR", installed.empty() ? std::string(DEMLAB_SOURCE_DIR) : installed);
}

std::string protocol_library_dir() { return env_or("DEMLAB_LUA_PATH", data_dir() + "/lua"); }
std::string materials_dir() { return env_or("DEMLAB_MATERIALS", data_dir() + "/materials"); }

}  // namespace demlab
