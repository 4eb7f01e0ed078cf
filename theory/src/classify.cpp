// Classification by the signs of γ and Φ (SPEC §5 table).
#include "granval/theory/classify.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace granval::theory {
namespace {
constexpr std::array<std::pair<FlowClass, std::string_view>, 7> kNames{{
    {FlowClass::XTu, "XTu"},
    {FlowClass::LTu, "LTu"},
    {FlowClass::USF, "USF"},
    {FlowClass::CTu_XTy, "CTu/XTy"},
    {FlowClass::LTy, "LTy"},
    {FlowClass::CTy, "CTy"},
    {FlowClass::Undefined, "Undefined"},
}};
}  // namespace

std::string_view class_name(FlowClass c) {
  for (const auto& [k, n] : kNames)
    if (k == c) return n;
  return "Undefined";
}

FlowClass class_from_name(std::string_view s) {
  for (const auto& [k, n] : kNames)
    if (n == s) return k;
  if (s == "CTu_XTy") return FlowClass::CTu_XTy;  // the enumerator's spelling
  return FlowClass::Undefined;
}

int sign_with_band(double x, double band) {
  if (std::isnan(x)) return 0;
  if (std::abs(x) <= band) return 0;
  return x > 0 ? 1 : -1;
}

// SPEC §5 table (rows: sign γ, sign Φ). "convex" there means a maximum (∩): XTu has γ > 0.
FlowClass classify(double gamma, double Phi, SignBands bands) {
  if (std::isnan(gamma) || std::isnan(Phi)) return FlowClass::Undefined;
  const int sg = sign_with_band(gamma, bands.gamma), sp = sign_with_band(Phi, bands.phi);
  if (sg > 0) return sp < 0 ? FlowClass::XTu : FlowClass::Undefined;  // γ > 0, Φ ≥ 0: none
  if (sg == 0) {
    if (sp < 0) return FlowClass::LTu;
    if (sp == 0) return FlowClass::USF;
    return FlowClass::Undefined;  // γ = 0 forces Φ = −A²/2 ≤ 0
  }
  if (sp < 0) return FlowClass::CTu_XTy;
  if (sp == 0) return FlowClass::LTy;
  return FlowClass::CTy;
}

}  // namespace granval::theory
