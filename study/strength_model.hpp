#pragma once
// Which form of the material's law a calibration uses: the plain law, or the
// law with its strength extension switched on (the schema's parameters that
// have an extension_on value, e.g. cimne_bonded's moment-carrying bonds), and
// why. Bonded discs and spheres with the plain law reach σc/σt of about 3-4
// (the monograph's §4.6), real rocks 8-25: a target beyond what the plain
// law's relation table reaches switches the extension on.
#include <string>

#include "engine/laws/contact_law.hpp"
#include "engine/laws/law_schema.hpp"

namespace demlab {

enum class ExtensionMode { automatic, on, off };

// Whether `params` set one of the schema's extension parameters to other than
// its default (the extension switched on, as a material file or an iterate has it).
bool extension_switched_on(const LawSchema& schema, const LawParams& params);

// "auto", "on", "off"; InputError naming --extension otherwise.
ExtensionMode parse_extension_mode(const std::string& s);

struct StrengthModel {
  bool extended = false;
  LawParams params;  // the starting parameters, with the extension's values when it is on, its defaults when off
  std::string name;    // "plain law" or "strength extension on (kr = 1, mr = 10)"
  std::string reason;  // one sentence, for the terminal and the report
};

// What the plain law and its extension are known to reach in σc/σt, from
// the relation tables of a plain sweep and of one with the extension on.
struct StrengthReach {
  double ratio_max = 0.0;           // the largest σc/σt of the plain table (0: unknown)
  std::string source;               // its path
  double extended_ratio_max = 0.0;  // the largest of the extension's table (0: none ships)
  std::string extended_source;
};

// The choice for a target σc/σt. In automatic mode the extension goes on
// when the material's parameters already switch it on (a value other than
// its default), or when the target exceeds the plain reach by more than
// tol_sigma, unless it exceeds the largest ratio of the extension's table by
// as much too: beyond its samples the extension reaches the ratio, if at all,
// only where bonds break inside the modulus window and E and ν are lost
// (sandstone_berea: σc/σt 55–57 in 2D at ν 0.73–0.79; in 3D its elastic
// iterates stop at 13), while the plain law keeps them (docs/calibration.md).
// It stays off when the law has none or no plain reach is known.
// InputError for mode `on` with a law that has no extension.
StrengthModel choose_strength_model(const LawSchema& schema, const LawParams& start, double target_ratio,
                                    ExtensionMode mode, const StrengthReach& reach, double tol_sigma);

}  // namespace demlab
