// Unit tests of the run JSON record (run_json.hpp): exactly the documented keys, NaN as null,
// and a lossless round trip of the keys it holds (baselines are read back with it).
#include "granval/validation/run_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "granval/validation/measure.hpp"
#include "granval/validation/synthetic.hpp"

namespace gv = granval::validation;
using granval::theory::FlowClass;

TEST(RunJson, HasExactlyTheDocumentedKeys) {
  // The key set is a contract with other tools (issue 4): top level, walls{} and cost{} must
  // hold exactly these keys, no more and no fewer.
  const auto m = gv::measure(gv::make_synthetic(gv::synthetic_example(FlowClass::CTy, 3)));
  const auto j = gv::run_json(m);
  std::set<std::string> top;
  for (const auto& [k, v] : j.items()) top.insert(k);
  std::set<std::string> want = {
      "case",  "method",           "seed",  "d",    "alpha",     "T_ratio", "dU",
      "class", "class_confidence", "walls", "cost", "convention"};
  for (const char* k :
       {"a", "gamma", "Phi", "K", "dT", "eta", "lambda", "theta_x", "theta_y", "phi"}) {
    want.insert(k);
    want.insert(std::string(k) + "_err");
  }
  EXPECT_EQ(top, want);
  EXPECT_EQ(std::set<std::string>(gv::run_json_keys().begin(), gv::run_json_keys().end()), want);
  std::set<std::string> walls;
  for (const auto& [k, v] : j["walls"].items()) walls.insert(k);
  EXPECT_EQ(walls, (std::set<std::string>{"T_lo", "T_lo_err", "T_hi", "T_hi_err", "n_lo",
                                          "n_lo_err", "n_hi", "n_hi_err", "slip_lo", "slip_lo_err",
                                          "slip_hi", "slip_hi_err"}));
  std::set<std::string> cost;
  for (const auto& [k, v] : j["cost"].items()) cost.insert(k);
  EXPECT_EQ(cost, (std::set<std::string>{"cpu_s", "wall_s", "particles", "collisions"}));
  EXPECT_EQ(j["class"], "CTy");
  EXPECT_EQ(j["convention"], gv::kMeasureConvention);
}

TEST(RunJson, NanIsNullAndRoundTrips) {
  // A value that is not available (λ* in USF, errors of a single block) is written as null
  // and read back as NaN; every other number comes back exactly (JSON doubles round-trip).
  auto m = gv::measure(gv::make_synthetic(gv::synthetic_example(FlowClass::LTu, 2)));
  m.lambda.err = std::nan("");
  const auto j = gv::run_json(m);
  EXPECT_TRUE(j["lambda_err"].is_null());
  const auto back = gv::measured_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_TRUE(std::isnan(back.lambda.err));
  EXPECT_EQ(back.gamma.value, m.gamma.value);
  EXPECT_EQ(back.walls.slip_hi.err, m.walls.slip_hi.err);
  EXPECT_EQ(back.classification.cls, FlowClass::LTu);
  EXPECT_EQ(back.classification.gamma_sign, m.classification.gamma_sign);
  EXPECT_EQ(back.d, 2);
  auto broken = j;
  broken.erase("Phi_err");
  try {
    gv::measured_from_json(broken);
    ADD_FAILURE() << "missing key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("missing key \"Phi_err\""), std::string::npos);
  }
}
