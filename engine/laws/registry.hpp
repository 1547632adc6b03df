#pragma once
// Contact laws by name. The registry knows no law: the built-in ones are a
// library of their own (materials/laws, register_builtin_laws) that the
// program adds at start-up with one explicit call, so the engine links
// without any law and the linker keeps every row (self-registering statics
// can be dropped from a static library). Third-party laws come as shared
// libraries exporting
//   extern "C" void demlab_register_laws(demlab::LawRegistry& registry);
// loaded by path (load_plugin, or DEMLAB_LAW_PLUGINS for the demlab command).
#include <memory>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/laws/contact_law.hpp"
#include "engine/laws/law_schema.hpp"

namespace demlab {

struct LawInfo {
  const LawSchema* schema;  // owned by the law's file, lives for the program
  std::unique_ptr<ContactLaw<2>> (*make2)(const LawParams&, double thickness);
  std::unique_ptr<ContactLaw<3>> (*make3)(const LawParams&, double thickness);
  const char* name() const { return schema->name; }
};

// add() is defined here, not in the engine library: a plugin calls it from
// its registration function, and the demlab executable exports no symbols.
class LawRegistry {
 public:
  // Throws InputError when the name is taken or the row is incomplete.
  void add(const LawInfo& info) {
    if (!info.schema || !info.schema->name || !info.make2 || !info.make3)
      input_error("contact-law registry: a row without a schema or a factory");
    for (const LawInfo& row : rows_)
      if (std::string(row.name()) == info.name()) input_error("contact law '", info.name(), "' registered twice");
    rows_.push_back(info);
  }
  // Throws InputError listing the known laws when the name is unknown.
  const LawInfo& find(const std::string& name) const;
  const std::vector<LawInfo>& rows() const { return rows_; }
  std::string names() const;  // "cimne_bonded, hertz_mindlin"
  // Throws InputError naming the path when it cannot be loaded.
  void load_plugin(const std::string& path);

 private:
  std::vector<LawInfo> rows_;
};

// The program's registry.
LawRegistry& law_registry();

// Shorthands on law_registry().
const LawInfo& find_law(const std::string& name);
const LawSchema& law_schema(const std::string& name);
template <int D>
std::unique_ptr<ContactLaw<D>> make_law(const std::string& name, const LawParams& params, double thickness);

// Loads each path of a ':'-separated list (the DEMLAB_LAW_PLUGINS variable).
void load_law_plugins(const std::string& paths);

}  // namespace demlab
