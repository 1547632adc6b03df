#include "engine/laws/registry.hpp"

#include <dlfcn.h>

#include "engine/core/error.hpp"

namespace demlab {

std::string LawRegistry::names() const {
  std::string known;
  for (const LawInfo& row : rows_) known += (known.empty() ? "" : ", ") + std::string(row.name());
  return known.empty() ? "none registered" : known;
}

const LawInfo& LawRegistry::find(const std::string& name) const {
  for (const LawInfo& row : rows_)
    if (name == row.name()) return row;
  input_error("unknown contact law '", name, "' (known: ", names(), ")");
}

void LawRegistry::load_plugin(const std::string& path) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) input_error("contact-law plugin '", path, "': cannot load: ", dlerror());
  using Register = void (*)(LawRegistry&);
  auto reg = reinterpret_cast<Register>(dlsym(handle, "demlab_register_laws"));
  if (!reg) input_error("contact-law plugin '", path, "': no function demlab_register_laws");
  try {
    reg(*this);
  } catch (const InputError& e) {
    input_error("contact-law plugin '", path, "': ", e.what());
  }
}

LawRegistry& law_registry() {
  static LawRegistry registry;
  return registry;
}

const LawInfo& find_law(const std::string& name) { return law_registry().find(name); }

const LawSchema& law_schema(const std::string& name) { return *find_law(name).schema; }

template <>
std::unique_ptr<ContactLaw<2>> make_law<2>(const std::string& name, const LawParams& params, double thickness) {
  return find_law(name).make2(params, thickness);
}

template <>
std::unique_ptr<ContactLaw<3>> make_law<3>(const std::string& name, const LawParams& params, double thickness) {
  return find_law(name).make3(params, thickness);
}

void load_law_plugins(const std::string& paths) {
  size_t start = 0;
  while (start <= paths.size()) {
    const size_t end = std::min(paths.find(':', start), paths.size());
    if (end > start) law_registry().load_plugin(paths.substr(start, end - start));
    start = end + 1;
  }
}

}  // namespace demlab
