// Internals shared by the case loader (load.cpp) and the library files (library.cpp): a strict
// TOML reader that records the line of every key, and the range checker.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granval/cases/case.hpp"

namespace granval::cases::detail {

inline constexpr int kMinPerLayer = 10;   // particles per sampling layer, at least (README)
inline constexpr int kMaxBlocks = 10000;  // sampling blocks, at most
// Blocks × layers, at most: every block's profiles stay in memory (16 fields of 8 bytes: 1.3 GB).
inline constexpr std::int64_t kMaxBlockLayers = 10000000;
// ---- Limits from the simulators (cases/README.md, "Limits: what the simulators can run") ----
// Every value check() accepts is one DSMC, EDMD and LAMMPS can run to its end; the reason for
// each limit is in the README, one line each.
inline constexpr double kMinTRatio = 1e-4, kMaxTRatio = 1e4;  // T+/T-
inline constexpr double kMaxDU = 100;                         // |U+ - U-| in sqrt(2T-/m)
inline constexpr double kMaxUMean = 100;                      // |U+ + U-|/2 in sqrt(2T-/m)
inline constexpr double kMinH = 0.1, kMaxH = 1e4;             // mean free paths
inline constexpr double kMinSolidFraction = 1e-4;
inline constexpr double kMaxSolidFraction = 0.45;     // LAMMPS's lattice start
inline constexpr double kMaxSolidFractionEdmd = 0.3;  // EDMD's random sequential insertion
inline constexpr double kMaxWarmup = 1e6;             // warmup_max, time units
inline constexpr double kMinBlockTime = 1e-3, kMaxBlockTime = 1e5;
inline constexpr double kMinCpu = 1, kMaxCpu = 1e7;  // sampling.max_cpu, CPU seconds
inline constexpr double kMaxPasses = 1e6;     // warmup_max / block_time: driver passes, at most
inline constexpr double kMaxSnapshots = 1e4;  // block_time / sample_interval, at most
// sample_interval <= block_time / kTestSubBlocks: each sub-block of a steady-state test
// (sim::kSubBlocks in run_driver.hpp) spans one interval at least.
inline constexpr int kTestSubBlocks = 8;
inline constexpr double kMinCellsPerMfp = 1e-2, kMaxCellsPerMfp = 100;
inline constexpr double kMinDtPerTcoll = 1e-3;
inline constexpr double kMinAspect = 1e-2, kMaxAspect = 100;
inline constexpr double kMinContactTime = 1e-6, kMaxContactTime = 1.0;  // 0 = method default
inline constexpr double kMaxStepsPerContact = 1000;
// LAMMPS steps in one block, at most (block_time * steps_per_contact / contact_time): one
// `run N` of LAMMPS takes N < 2^31.
inline constexpr double kMaxLammpsStepsPerBlock = 1e9;

// A file the loader reads (case, preset, sweep, rule set) is text of at most this size.
inline constexpr std::size_t kMaxFileBytes = 1u << 24;
// The class names of SPEC §5 (theory::class_name spells them alike; cases does not depend on
// theory).
inline const std::vector<std::string> kClassNames = {"XTu", "LTu", "USF", "CTu/XTy", "LTy", "CTy"};

std::string fmt_num(double x);
std::string join(const std::vector<std::string>& v);
std::string node_text(const toml::node& n);
toml::table parse_toml(const std::string& text, const std::string& file);
// The text of a regular file; `what` names it in errors ("case file", "preset file", …).
std::string read_text(const std::string& path, const char* what);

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
  void read(const toml::table& t, const std::string& p, const std::string& k,
            std::vector<Method>& out);
  // A name of the vocabulary: unknown names are errors listing the valid ones.
  template <class E>
  void read_name(const toml::table& t, const std::string& p, const std::string& k, E& out,
                 std::optional<E> (*parse)(std::string_view),
                 const std::vector<std::string>& valid) {
    std::string s;
    if (!get(t, p, k)) return;
    read(t, p, k, s);
    const auto e = parse(s);
    if (!e)
      fail(line_of(full(p, k)), full(p, k) + " = \"" + s + "\", expected one of: " + join(valid));
    out = *e;
  }
};

// Range checks: "<file>:<line>: <key> = <value>, expected <allowed>" (line when known).
struct Checker {
  std::string file;
  const std::map<std::string, int>* lines = nullptr;
  [[noreturn]] void bad(const std::string& key, const std::string& value,
                        const std::string& expected) const;
  void in(const std::string& key, const std::string& value,
          const std::vector<std::string>& allowed) const;
};

// ---- rules (rules.cpp) ------------------------------------------------------------------------

// The rule keys of cases/README.md; `defaults` tables of rule sets take all but `id`.
extern const std::vector<std::string> kRuleKeys;

// Reads the rule keys present in `t` into `rule` (names parsed into the vocabulary, with the
// line of the key in errors). `keys`: the keys allowed in `t`.
void read_rule_keys(Reader& r, const toml::table& t, const std::string& prefix, Rule& rule,
                    const std::vector<std::string>& keys);
// Values every [[rules]] table of a file starts from ([defaults] of a set, [rule_defaults] of a
// case); has_quantity: the defaults name the quantity, so a rule may omit it.
struct RuleDefaults {
  Rule rule;
  bool has_quantity = false;
  std::string prefix;  // "defaults", "rule_defaults": a rule's inherited key has its line there
};
// [[rules]] of a table: each starts from `defaults` and gets `origin`; its id defaults to the
// name of its quantity.
std::vector<Rule> read_rules(Reader& r, const toml::table& root, const std::string& prefix,
                             const RuleDefaults& defaults, const std::string& origin);
// The rules of a case body (`c`, with its methods and expected class already read) or of a
// sweep (c = nullptr): its rule_sets from `library`/rules/, its own [[rules]], then
// [excluded_rules] and [overrides.<id>], each rule checked (check_rule). Set rules adapt to the
// case: their methods are intersected with the case's (a rule left with none is dropped), and a
// cross-check against a method the case does not run is dropped. Ids are unique across all.
void read_case_rules(Reader& r, const toml::table& root, const std::string& prefix,
                     const std::string& library, const Case* c, std::vector<std::string>& rule_sets,
                     std::vector<Rule>& rules);
// Range and consistency checks of one rule (sweep: the rule belongs to a sweep, not a case).
void check_rule(const Rule& r, const std::string& rp, const Checker& k, const Case* c, bool sweep);

void read_case_body(Reader& r, const toml::table& root, const std::string& prefix, Case& c,
                    const std::vector<std::string>& extra_top_keys, const std::string& library);
void check(const Case& c, const Checker& k);

}  // namespace granval::cases::detail
