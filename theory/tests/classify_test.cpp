// Tests of the SPEC §5 classification by the signs of γ and Φ, and of the class names.
#include "granval/theory/classify.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gt = granval::theory;
using gt::FlowClass;

TEST(Classify, EveryTableRow) {
  // One case per row of the SPEC §5 table (sign γ, sign Φ) with zero bands. XTu has γ > 0
  // (T(s) = −mγs² + … has a maximum: "convex" in the seed's reversed naming).
  EXPECT_EQ(gt::classify(0.02, -1.0), FlowClass::XTu);
  EXPECT_EQ(gt::classify(0.0, -1.0), FlowClass::LTu);
  EXPECT_EQ(gt::classify(0.0, 0.0), FlowClass::USF);
  EXPECT_EQ(gt::classify(-0.02, -1.0), FlowClass::CTu_XTy);
  EXPECT_EQ(gt::classify(-0.02, 0.0), FlowClass::LTy);
  EXPECT_EQ(gt::classify(-0.02, 0.5), FlowClass::CTy);
}

TEST(Classify, CombinationsOutsideTableAreUndefined) {
  // γ > 0 with Φ ≥ 0 is not a state (SPEC §5); γ = 0 forces Φ = −A²/2 ≤ 0, so (0, +) is not
  // either; NaN input has no sign.
  EXPECT_EQ(gt::classify(0.02, 0.0), FlowClass::Undefined);
  EXPECT_EQ(gt::classify(0.02, 0.3), FlowClass::Undefined);
  EXPECT_EQ(gt::classify(0.0, 0.3), FlowClass::Undefined);
  EXPECT_EQ(gt::classify(std::nan(""), -1.0), FlowClass::Undefined);
  EXPECT_EQ(gt::classify(-0.1, std::nan("")), FlowClass::Undefined);
}

TEST(Classify, BandsMakeSmallValuesZero) {
  // A value with |x| <= band counts as 0 (inclusive edge); just outside it keeps its sign.
  const gt::SignBands b{0.01, 0.1};
  EXPECT_EQ(gt::sign_with_band(0.01, 0.01), 0);
  EXPECT_EQ(gt::sign_with_band(-0.0100001, 0.01), -1);
  EXPECT_EQ(gt::sign_with_band(0.0100001, 0.01), 1);
  EXPECT_EQ(gt::classify(0.005, -1.0, b), FlowClass::LTu);
  EXPECT_EQ(gt::classify(-0.005, 0.05, b), FlowClass::USF);
  EXPECT_EQ(gt::classify(-0.05, 0.05, b), FlowClass::LTy);
  EXPECT_EQ(gt::classify(-0.05, -0.05, b), FlowClass::LTy);
  EXPECT_EQ(gt::classify(-0.05, 0.2, b), FlowClass::CTy);
  EXPECT_EQ(gt::classify(0.05, -0.2, b), FlowClass::XTu);
  EXPECT_EQ(gt::classify(0.05, -0.05, b), FlowClass::Undefined);  // γ > 0, Φ "= 0"
  // Without bands the same values keep their signs.
  EXPECT_EQ(gt::classify(0.005, -1.0), FlowClass::XTu);
  EXPECT_EQ(gt::classify(-0.05, -0.05), FlowClass::CTu_XTy);
}

TEST(Classify, NamesRoundTrip) {
  // class_name/class_from_name are inverse; "CTu/XTy" is the printed name of CTu_XTy and the
  // enumerator spelling is accepted too; unknown names give Undefined.
  for (FlowClass c : {FlowClass::XTu, FlowClass::LTu, FlowClass::USF, FlowClass::CTu_XTy,
                      FlowClass::LTy, FlowClass::CTy, FlowClass::Undefined})
    EXPECT_EQ(gt::class_from_name(gt::class_name(c)), c);
  EXPECT_EQ(gt::class_name(FlowClass::CTu_XTy), "CTu/XTy");
  EXPECT_EQ(gt::class_from_name("CTu_XTy"), FlowClass::CTu_XTy);
  EXPECT_EQ(gt::class_from_name("xtu"), FlowClass::Undefined);
  EXPECT_EQ(gt::class_from_name(""), FlowClass::Undefined);
}
