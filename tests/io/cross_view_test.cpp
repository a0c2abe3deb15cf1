#include "pidloc/io/cross_view.h"

#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;

TEST(CrossView, MetresPerPixelOfTheKittiTiles) {
  // HighlyAccurate's 0.2 m/px tiles: 156543.03392 cos(49.015 deg) / 2^18 / 2.
  EXPECT_NEAR(cross_view::metresPerPixel(), 0.19583, 1e-5);
  EXPECT_EQ(cross_view::kTileSize, 512);
}

TEST(CrossView, ParsesTrainingAndTestSplitLines) {
  const auto entries = parseSplitFile(
      "2011_09_26/2011_09_26_drive_0001_sync/0000000000.png\n"
      "2011_09_26/2011_09_26_drive_0001_sync/0000000007.png -0.25 0.5 1.0\n",
      "test1_files.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].drive, "2011_09_26_drive_0001_sync");
  EXPECT_EQ(entries[0].frame, "0000000000");
  EXPECT_FALSE(entries[0].shift_x.has_value());
  EXPECT_DOUBLE_EQ(*entries[1].shift_x, -0.25);
  EXPECT_DOUBLE_EQ(*entries[1].theta, 1.0);
  const CrossViewLayout layout("/data");
  EXPECT_EQ(layout.satelliteTile(entries[1]).string(),
            "/data/satmap/2011_09_26/2011_09_26_drive_0001_sync/0000000007.png");
  EXPECT_EQ(layout.groundImage(entries[1]).string(),
            "/data/raw_data/2011_09_26/2011_09_26_drive_0001_sync/image_02/data/0000000007.png");
}

TEST(CrossView, SplitFileRoundTripAndErrors) {
  ScratchDir dir;
  std::vector<SplitEntry> entries(1);
  entries[0].date = "d";
  entries[0].drive = "drv";
  entries[0].frame = "0000000003";
  entries[0].shift_x = 0.1;
  entries[0].shift_y = -0.2;
  entries[0].theta = 0.3;
  writeSplitFile(dir / "test2_files.txt", entries);
  const auto back = readSplitFile(dir / "test2_files.txt");
  EXPECT_EQ(back[0].name(), "d/drv/0000000003.png");
  EXPECT_NEAR(*back[0].shift_y, -0.2, 1e-9);
  expectDataError([] { parseSplitFile("a/b/c.png 0.1 0.2\n", "s.txt"); },
                  {"s.txt", "line 1", "3 fields"});
  expectDataError([] { parseSplitFile("a/b/c.png 0.1 0.2 1.5\n", "s.txt"); }, {"[-1, 1]"});
  expectDataError([] { parseSplitFile("just_a_name.png\n", "s.txt"); }, {"date/drive/frame.png"});
  expectDataError([] { parseSplitFile("\n\n", "s.txt"); }, {"empty"});
}

}  // namespace
}  // namespace pidloc
