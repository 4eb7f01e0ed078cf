// Unit tests of rule sets (cases/rules/*.toml) and the vocabulary (cases/README.md): a rule is
// written once, in a set or a case file; a case says which sets it uses, with exclusions and
// per-id overrides that must say why; every name of the vocabulary round-trips.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "granval/cases/library.hpp"
#include "granval/cases/load.hpp"

namespace gc = granval::cases;
namespace fs = std::filesystem;

namespace {

const std::string kDir = std::string(GRANVAL_SOURCE_DIR) + "/cases";

// A scratch case library with one rule set, "grad_test", in a directory of the running test's
// own: ctest runs the tests of this file as parallel processes, and one of them adds a set file
// (a shared directory let another read it, or read grad_test.toml while it was rewritten).
std::string scratch_library() {
  const fs::path dir = fs::path(testing::TempDir()) /
                       ("granval_rule_sets_" +
                        std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::create_directories(dir / "rules");
  std::ofstream(dir / "rules" / "grad_test.toml") << R"(description = "test set"
[defaults]
reference = "grad"
kind = "theory-limitation"
n_sigma = 2.0

[[rules]]
id = "eta_vs_grad"
quantity = "eta"
tol_rel = 0.05
source = "set source"

[[rules]]
quantity = "gamma_sign"
source = "sign source"

[[rules]]
id = "a_vs_dsmc"
quantity = "a"
reference = "dsmc"
methods = ["edmd", "lammps"]
source = "cross-check source"
)";
  return dir.string();
}

const std::string kCase = R"(expected_class = "CTy"
methods = ["dsmc"]
rule_sets = ["grad_test"]

[dsmc]
N = 20000
)";

std::string error_of(const std::string& text, const std::string& lib) {
  try {
    gc::parse_case(text, "cases/t.toml", lib);
  } catch (const gc::CaseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RuleSets, SetRulesTakeDefaultsAndAdaptToTheCase) {
  // The set's defaults fill every rule; an id defaults to the quantity's name; a cross-check
  // against a method the case does not run is dropped (the set is generic).
  const gc::Case c = gc::parse_case(kCase, "cases/t.toml", scratch_library());
  ASSERT_EQ(c.rules.size(), 2u);
  EXPECT_EQ(c.rules[0].id, "eta_vs_grad");
  EXPECT_EQ(c.rules[0].reference, gc::Reference::grad);
  EXPECT_EQ(c.rules[0].tol.kind, gc::ToleranceKind::theory_limitation);
  EXPECT_EQ(c.rules[0].tol.rel, 0.05);
  EXPECT_EQ(c.rules[0].origin, "rules/grad_test.toml");
  EXPECT_EQ(c.rules[1].id, "gamma_sign");
  // With edmd the cross-check stays, its methods intersected with the case's.
  const gc::Case two = gc::parse_case(
      R"(expected_class = "CTy"
methods = ["dsmc", "edmd"]
rule_sets = ["grad_test"]
)",
      "cases/t.toml", scratch_library());
  ASSERT_EQ(two.rules.size(), 3u);
  EXPECT_EQ(two.rules[2].methods, std::vector<gc::Method>{gc::Method::edmd});
}

TEST(RuleSets, OverrideChangesOneRuleAndMustSayWhy) {
  // [overrides.<id>] changes keys of one rule and replaces its source; without a source it is
  // an error, and so is an id no rule has.
  const std::string lib = scratch_library();
  const gc::Case c =
      gc::parse_case(kCase + "\n[overrides.eta_vs_grad]\ntol_rel = 0.1\nsource = \"case reason\"\n",
                     "cases/t.toml", lib);
  EXPECT_EQ(c.rules[0].tol.rel, 0.1);
  EXPECT_EQ(c.rules[0].tol.source, "case reason");
  EXPECT_EQ(c.rules[0].tol.n_sigma, 2.0) << "keys not overridden keep the set's values";
  EXPECT_EQ(c.rules[0].origin, "t.toml (overrides rules/grad_test.toml)");
  EXPECT_EQ(error_of(kCase + "\n[overrides.eta_vs_grad]\ntol_rel = 0.1\n", lib),
            "cases/t.toml:8: overrides.eta_vs_grad.source = (missing), expected a source saying "
            "why this case changes the rule (STYLE §4)");
  EXPECT_EQ(error_of(kCase + "\n[overrides.nope]\nsource = \"x\"\n", lib),
            "cases/t.toml:8: overrides.nope = {…}, expected a rule id: eta_vs_grad, gamma_sign");
}

TEST(RuleSets, ExclusionNeedsAReasonAndAnExistingId) {
  // [excluded_rules] id = "reason" drops a set rule from this case, with the reason.
  const std::string lib = scratch_library();
  const gc::Case c = gc::parse_case(
      kCase + "\n[excluded_rules]\ngamma_sign = \"at the transition\"\n", "cases/t.toml", lib);
  ASSERT_EQ(c.rules.size(), 1u);
  EXPECT_EQ(c.rules[0].id, "eta_vs_grad");
  EXPECT_NE(error_of(kCase + "\n[excluded_rules]\ngamma_sign = \"\"\n", lib)
                .find("excluded_rules.gamma_sign = \"\", expected the reason"),
            std::string::npos);
  EXPECT_NE(error_of(kCase + "\n[excluded_rules]\nx = \"why\"\n", lib)
                .find("excluded_rules.x = \"why\", expected a rule id: eta_vs_grad, gamma_sign"),
            std::string::npos);
}

TEST(RuleSets, UnknownSetAndDuplicateIdAreErrors) {
  // A set name that has no file lists the sets there; a case rule with a set rule's id is an
  // error naming the duplicate (a rule is written once).
  const std::string lib = scratch_library();
  EXPECT_EQ(error_of("rule_sets = [\"grad_tset\"]\n", lib),
            "cases/t.toml:1: rule_sets = \"grad_tset\", expected one of: grad_test (" + lib +
                "/rules/*.toml)");
  EXPECT_NE(error_of(kCase + "\n[[rules]]\nid = \"eta_vs_grad\"\nquantity = \"eta\"\n"
                             "reference = \"grad\"\nsource = \"again\"\n",
                     lib)
                .find("rules[0].id = \"eta_vs_grad\", expected an id unique within the case"),
            std::string::npos);
  EXPECT_NE(error_of("rule_sets = [\"grad_test\"]\n", "").find("parsed without a case library"),
            std::string::npos);
}

TEST(RuleSets, SetRuleNeedingTheCaseIsCheckedInTheCase) {
  // A set rule of reference "expected" needs the case's expected_class: the error points at the
  // case's rule_sets line and names the set and the rule.
  const std::string lib = scratch_library();
  std::ofstream(fs::path(lib) / "rules" / "seed.toml")
      << "[[rules]]\nquantity = \"class\"\nreference = \"expected\"\nsource = \"seed\"\n";
  EXPECT_EQ(error_of("methods = [\"dsmc\"]\nrule_sets = [\"seed\"]\n", lib),
            "cases/t.toml:2: rule_sets[seed].class.reference = \"expected\", expected an "
            "expected_class in the case for reference \"expected\"");
  fs::remove(fs::path(lib) / "rules" / "seed.toml");
}

TEST(RuleSets, CommittedSetsLoadAndNoRuleIsWrittenTwice) {
  // Every committed set is used by some case or sweep, and no rule id is defined both in a set
  // and again verbatim in a case file (the repetition issue 11 removed).
  std::set<std::string> used;
  for (const auto& f : gc::case_files(kDir))
    for (const auto& s : gc::load_case(f).rule_sets) used.insert(s);
  for (const auto& f : gc::sweep_files(kDir)) {
    const gc::Sweep sw = gc::load_sweep(f);
    for (const auto& s : sw.rule_sets) used.insert(s);
    for (const auto& c : sw.grid_cases)
      for (const auto& s : c.rule_sets) used.insert(s);
  }
  for (const auto& e : fs::directory_iterator(kDir + "/rules"))
    EXPECT_TRUE(used.count(e.path().stem().string())) << e.path() << " is used by no case";
  const gc::Case a = gc::load_case(kDir + "/system_A.toml");
  for (const auto& r : a.rules) EXPECT_EQ(r.origin.rfind("rules/", 0), 0u) << r.id;
}

TEST(Vocabulary, EveryNameRoundTripsAndIsDocumented) {
  // Each enum value has one name that parses back to it, a scope, allowed references and a
  // line of documentation; every name is documented in validation/README.md (whose table
  // `granval vocabulary` prints from this table).
  std::ifstream in(std::string(GRANVAL_SOURCE_DIR) + "/validation/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (gc::Quantity q : gc::all_quantities()) {
    const gc::QuantityInfo i = gc::info(q);
    SCOPED_TRACE(std::string(i.name));
    EXPECT_EQ(gc::quantity_from_name(i.name), q);
    EXPECT_NE(i.references, 0) << "a quantity nothing can judge";
    EXPECT_FALSE(i.doc.empty());
    EXPECT_NE(readme.find("`" + std::string(i.name) + "`"), std::string::npos)
        << "not in validation/README.md";
  }
  for (gc::Reference r : gc::all_references()) {
    EXPECT_EQ(gc::reference_from_name(gc::name(r)), r);
    EXPECT_NE(readme.find("`" + std::string(gc::name(r)) + "`"), std::string::npos)
        << gc::name(r) << " not in validation/README.md";
  }
  for (gc::Method m : gc::all_methods()) {
    EXPECT_EQ(gc::method_from_name(gc::name(m)), m);
    EXPECT_EQ(gc::as_method(gc::as_reference(m)), m);
  }
  for (const auto& k : gc::tolerance_kind_names()) EXPECT_TRUE(gc::tolerance_kind_from_name(k));
  EXPECT_FALSE(gc::quantity_from_name("T_lo_wall"));
}

TEST(Vocabulary, LoaderAcceptsEveryQuantityWithEachAllowedReference) {
  // The loader accepts a rule of every quantity against every reference the table allows
  // (and rejects the others): the vocabulary and the loader cannot diverge.
  for (gc::Quantity q : gc::all_quantities()) {
    const gc::QuantityInfo i = gc::info(q);
    const bool sweep = i.scope == gc::Scope::sweep;
    for (gc::Reference r : gc::all_references()) {
      SCOPED_TRACE(std::string(i.name) + " vs " + std::string(gc::name(r)));
      std::string rule = "[[rules]]\nquantity = \"" + std::string(i.name) + "\"\nreference = \"" +
                         std::string(gc::name(r)) + "\"\nsource = \"s\"\nvalue = 1.0\n";
      if (gc::as_method(r) && r != gc::Reference::dsmc) rule += "methods = [\"dsmc\"]\n";
      if (r == gc::Reference::dsmc) rule += "methods = [\"edmd\"]\n";
      std::string err;
      try {
        if (sweep) {
          const std::string p = testing::TempDir() + "/v_sweep.toml";
          std::ofstream(p) << "members = [\"system_A\"]\n" << rule;
          gc::load_sweep(p);
        } else {
          gc::parse_case(
              "expected_class = \"CTy\"\nmethods = [\"dsmc\", \"edmd\", \"lammps\"]\n" + rule,
              "cases/t.toml");
        }
      } catch (const gc::CaseError& e) {
        err = e.what();
      }
      const bool cross = gc::as_method(r).has_value();
      if (gc::allows(q, r) && !(sweep && cross))
        EXPECT_EQ(err, "");
      else
        EXPECT_NE(err, "");
    }
  }
}
