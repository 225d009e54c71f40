// The stylize commands' --range, --blend and --parts
// (client/common/edit_region_flags.h) in-process: the flags into an engine
// EditRegion, and the shape errors naming the flag.
#include "client/common/edit_region_flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace circumplex::client {
namespace {

TEST(EditRegionFlags, NoFlagIsTheWholeClip) {
  const auto region = EditRegionFromFlags(EditRegionFlags{});
  ASSERT_TRUE(region.ok()) << region.status().ToString();
  EXPECT_TRUE(region->IsWhole());
}

TEST(EditRegionFlags, RangeBlendAndPartsFillTheRegion) {
  EditRegionFlags flags;
  flags.range = {2.0, 6.0};
  flags.blend = {0.5, 0.25};
  flags.parts = "upper,arms";
  const auto region = EditRegionFromFlags(flags);
  ASSERT_TRUE(region.ok()) << region.status().ToString();
  EXPECT_EQ(region->start_s, 2.0);
  EXPECT_EQ(region->end_s, 6.0);
  EXPECT_EQ(region->blend_in_s, 0.5);
  EXPECT_EQ(region->blend_out_s, 0.25);
  EXPECT_TRUE(region->Has(BodyRegion::kUpper));
  EXPECT_TRUE(region->Has(BodyRegion::kArms));
  EXPECT_FALSE(region->Has(BodyRegion::kLower));
  EXPECT_FALSE(region->Has(BodyRegion::kHead));
  EXPECT_FALSE(region->Has(BodyRegion::kRoot));
}

TEST(EditRegionFlags, BlendNeedsARange) {
  EditRegionFlags flags;
  flags.blend = {0.5, 0.5};
  const auto region = EditRegionFromFlags(flags);
  ASSERT_FALSE(region.ok());
  EXPECT_EQ(region.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(region.status().message().find("--blend needs --range"), std::string::npos);
}

TEST(EditRegionFlags, AnUnknownPartIsNamed) {
  for (const std::string parts : {"upper,legs", "Upper", "upper,,arms", "arms,"}) {
    EditRegionFlags flags;
    flags.parts = parts;
    const auto region = EditRegionFromFlags(flags);
    ASSERT_FALSE(region.ok()) << parts;
    EXPECT_NE(region.status().message().find("--parts: '"), std::string::npos)
        << parts << ": " << region.status().ToString();
    EXPECT_NE(region.status().message().find("is not a body part"), std::string::npos) << parts;
  }
}

TEST(EditRegionFlags, RangeAndBlendTakeTwoValuesEach) {
  CLI::App app;
  EditRegionFlags flags;
  AddEditRegionFlags(&app, &flags);
  app.parse(std::vector<std::string>{"root,head", "--parts", "0.5", "0.5", "--blend", "6", "2",
                                     "--range"});
  EXPECT_EQ(flags.range, (std::vector<double>{2.0, 6.0}));
  EXPECT_EQ(flags.blend, (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(flags.parts, "root,head");

  CLI::App short_app;
  EditRegionFlags short_flags;
  AddEditRegionFlags(&short_app, &short_flags);
  EXPECT_THROW(short_app.parse(std::vector<std::string>{"2", "--range"}), CLI::ParseError);
}

}  // namespace
}  // namespace circumplex::client
