// Internals shared by the case loader (load.cpp) and the library files (library.cpp): a strict
// TOML reader that records the line of every key, and the range checker.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"

namespace granval::cases::detail {

inline constexpr int kMinPerLayer = 10;  // particles per sampling layer, at least (README)

std::string fmt_num(double x);
std::string join(const std::vector<std::string>& v);
std::string node_text(const toml::node& n);
toml::table parse_toml(const std::string& text, const std::string& file);
std::string read_text(const std::string& path);

// Reads typed values from TOML tables; every fault throws CaseError "<file>:<line>: …".
struct Reader {
  std::string file;
  std::map<std::string, int> lines;  // full key ("physics.alpha") → line

  [[noreturn]] void fail(int line, const std::string& msg) const;
  static std::string full(const std::string& prefix, const std::string& key);
  int line_of(const std::string& key) const;
  void check_keys(const toml::table& t, const std::string& prefix,
                  const std::vector<std::string>& allowed) const;
  const toml::node* get(const toml::table& t, const std::string& prefix, const std::string& key);
  const toml::table* table(const toml::table& t, const std::string& prefix, const std::string& key);
  void read(const toml::table& t, const std::string& p, const std::string& k, double& out);
  void read(const toml::table& t, const std::string& p, const std::string& k, std::int64_t& out);
  void read(const toml::table& t, const std::string& p, const std::string& k, int& out);
  void read(const toml::table& t, const std::string& p, const std::string& k, bool& out);
  void read(const toml::table& t, const std::string& p, const std::string& k, std::string& out);
  void read(const toml::table& t, const std::string& p, const std::string& k,
            std::vector<std::string>& out);
  void read(const toml::table& t, const std::string& p, const std::string& k,
            std::vector<double>& out);
};

// Range checks: "<file>:<line>: <key> = <value>, expected <allowed>" (line when known).
struct Checker {
  std::string file;
  const std::map<std::string, int>* lines = nullptr;
  [[noreturn]] void bad(const std::string& key, const std::string& value,
                        const std::string& expected) const;
  void in(const std::string& key, const std::string& value,
          const std::vector<std::string>& allowed) const;
  void rule_fields(const std::string& rp, const std::string& quantity,
                   const std::vector<std::string>& quantities, const std::string& reference,
                   const std::vector<std::string>& references, const std::string& kind,
                   double n_sigma, double tol_abs, double tol_rel, const std::string& source) const;
};

void read_rule_common(Reader& r, const toml::table& t, const std::string& p, std::string& id,
                      std::string& quantity, std::string& reference, std::string& kind,
                      double& n_sigma, double& tol_abs, double& tol_rel, bool& known,
                      std::string& source);
void read_case_body(Reader& r, const toml::table& root, const std::string& prefix, Case& c,
                    const std::vector<std::string>& extra_top_keys);
void check(const Case& c, const Checker& k);

}  // namespace granval::cases::detail
