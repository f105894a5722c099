// DemRegion and OverlapBand: depths and weights against their closed forms.
#include <coupling/overlap_band.h>

#include <gtest/gtest.h>

#include "coupling_test_helpers.h"

#include <cmath>
#include <stdexcept>
#include <string>

using coupling::DemRegion;
using coupling::OverlapBand;
using dealii::Point;

using coupling_test::error_of;

TEST(DemRegion, BoxDepthIsTheDistanceToTheNearestCoupledFace)
{
  const auto all = DemRegion<2>::box(Point<2>(0, 0), Point<2>(10, 5));
  EXPECT_DOUBLE_EQ(all.depth(Point<2>(1, 2)), 1);
  EXPECT_DOUBLE_EQ(all.depth(Point<2>(5, 2.5)), 2.5);
  EXPECT_DOUBLE_EQ(all.depth(Point<2>(13, 9)), -5); // 3-4-5 from the corner
  EXPECT_FALSE(all.contains(Point<2>(11, 2)));
  // Only the left face coupled: the top (a free surface) carries no band.
  const auto left = DemRegion<2>::box(Point<2>(0, 0), Point<2>(10, 5), {true, false, false, false});
  EXPECT_DOUBLE_EQ(left.depth(Point<2>(8, 4.9)), 8);
  const auto box3 = DemRegion<3>::box(Point<3>(0, 0, 0), Point<3>(4, 4, 4),
                                      {false, false, false, false, true, false});
  EXPECT_DOUBLE_EQ(box3.depth(Point<3>(0.1, 0.2, 3)), 3);
  const auto none = DemRegion<2>::box(Point<2>(0, 0), Point<2>(1, 1), {false, false, false, false});
  EXPECT_TRUE(std::isinf(none.depth(Point<2>(0.5, 0.5))));
}

TEST(DemRegion, PolygonDepthAndContainment)
{
  // A trapezoid (a slope): bottom and back coupled, the face and crest free.
  const std::vector<Point<2>> v     = {Point<2>(0, 0), Point<2>(10, 0), Point<2>(6, 4), Point<2>(0, 4)};
  const auto                  slope = DemRegion<2>::polygon(v, {true, false, false, true});
  EXPECT_TRUE(slope.contains(Point<2>(7, 1)));
  EXPECT_FALSE(slope.contains(Point<2>(9, 3)));
  EXPECT_DOUBLE_EQ(slope.depth(Point<2>(7, 1)), 1);
  EXPECT_DOUBLE_EQ(slope.depth(Point<2>(2, 3.5)), 2);
  // Outside: the distance to the nearest edge, coupled or not (the face here).
  EXPECT_NEAR(slope.depth(Point<2>(10, 4)), -4 / std::sqrt(2.0), 1e-12);
  EXPECT_NE(error_of([] {
              DemRegion<2>::polygon({Point<2>(0, 0), Point<2>(1, 0)});
            }).find("at least 3"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              DemRegion<2>::polygon(v, {true, false});
            }).find("4 coupled-edge flags expected, 2"),
            std::string::npos);
}

TEST(DemRegion, AnnulusAndCylinderAreCoupledAtTheirOuterSurface)
{
  const auto ring = DemRegion<2>::annulus(Point<2>(1, 1), 1, 3);
  EXPECT_DOUBLE_EQ(ring.depth(Point<2>(3, 1)), 1);
  EXPECT_DOUBLE_EQ(ring.depth(Point<2>(1.5, 1)), -0.5); // in the opening
  EXPECT_DOUBLE_EQ(ring.depth(Point<2>(1, 5)), -1);
  EXPECT_TRUE(ring.contains(Point<2>(1, 3.5)));
  dealii::Tensor<1, 3> z;
  z[2]            = 2;
  const auto tube = DemRegion<3>::cylinder(Point<3>(0, 0, 0), z, 0.5, 3);
  EXPECT_DOUBLE_EQ(tube.depth(Point<3>(2, 0, 7)), 1);
  EXPECT_FALSE(tube.contains(Point<3>(0.1, 0.1, 7)));
  EXPECT_NE(error_of([] { DemRegion<2>::annulus(Point<2>(), 2, 1); }).find("inner radius < outer radius"),
            std::string::npos);
  EXPECT_NE(error_of([] { DemRegion<3>::annulus(Point<3>(), 1, 2); }).find("2D region"), std::string::npos);
  EXPECT_NE(error_of([] { DemRegion<2>::box(Point<2>(1, 0), Point<2>(0, 1)); }).find("upper corner"),
            std::string::npos);
}

TEST(OverlapBand, CosineWeightClampedInTheBand)
{
  const OverlapBand<2> band(DemRegion<2>::box(Point<2>(0, 0), Point<2>(10, 10)), 1.0, 0.05);
  EXPECT_DOUBLE_EQ(band.dem_weight(Point<2>(5, 5)), 1);  // DEM only
  EXPECT_DOUBLE_EQ(band.dem_weight(Point<2>(-1, 5)), 0); // far field only
  EXPECT_NEAR(band.dem_weight(Point<2>(0.5, 5)), 0.5, 1e-15);
  // depth 0.25: phi = 0.75, alpha = (1 + cos(0.75 pi)) / 2
  EXPECT_NEAR(band.dem_weight(Point<2>(5, 0.25)), (1 - std::sqrt(0.5)) / 2, 1e-15);
  EXPECT_DOUBLE_EQ(band.dem_weight(Point<2>(0.001, 5)), 0.05); // clamped below
  EXPECT_DOUBLE_EQ(band.dem_weight(Point<2>(0.999, 5)), 0.95); // clamped above
  EXPECT_DOUBLE_EQ(band.fe_weight(Point<2>(5, 0.25)), 1 - band.dem_weight(Point<2>(5, 0.25)));
  EXPECT_TRUE(band.in_band(Point<2>(0.5, 5)));
  EXPECT_FALSE(band.in_band(Point<2>(1.5, 5)));
  const auto region = DemRegion<2>::box(Point<2>(0, 0), Point<2>(1, 1));
  EXPECT_NE(error_of([&] { OverlapBand<2>(region, 0.0); }).find("positive length"), std::string::npos);
  EXPECT_NE(error_of([&] { OverlapBand<2>(region, 1.0, 0.5); }).find("(0, 0.5)"), std::string::npos);
}
