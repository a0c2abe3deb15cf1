// `pidloc mosaic` on a layout that holds only the cross-view satmap/ tiles (the fixture drive's,
// its GeoTIFFs left out): the mosaic matches the simulator's GeoTIFF to a tenth of a pixel, and
// `pidloc run` and `pidloc eval --tiles around-start` then work on that layout.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/map_agreement.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/text.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/run_program.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::pipelineData;
using testing::runPidloc;
using testing::ScratchDir;

// The fixture's layout without satellite/: the dataset as it is downloaded.
fs::path tilesOnlyLayout(const fs::path& dir) {
  const fs::path root = dir / "layout";
  fs::create_directories(root);
  for (const char* name : {"raw_data", "satmap", "train_files.txt", "test1_files.txt"}) {
    fs::create_symlink(pipelineData().root / "data" / name, root / name);
  }
  return root;
}

TEST(MosaicCommand, TilesAloneGiveTheDrivesMapAndTheHonestProtocolRunsOnIt) {
  ScratchDir dir;
  const fs::path root = tilesOnlyLayout(dir.path());
  const std::string drive = pipelineData().drive.filename().string();
  auto r = runPidloc("mosaic --quiet --data " + root.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(drive + ": 40 tiles"), std::string::npos) << r.output;

  const SatelliteMap reference = SatelliteMap::open(pipelineData().map);
  const SatelliteMap mosaic = SatelliteMap::open(root / "satellite" / (drive + ".tif"));
  ASSERT_TRUE(mosaic.origin());
  const auto sequence = Sequence::open(pipelineData().drive);
  const LocalEnuFrame enu(*reference.origin());
  std::vector<Eigen::Vector2d> centres;
  for (const OxtsPacket& p : *sequence->oxts())
    centres.push_back(enu.poseOf(p).translation().head<2>());
  const std::vector<TileAgreement> tiles = compareMaps(reference, mosaic, centres, 256);
  ASSERT_EQ(tiles.size(), centres.size());
  for (const TileAgreement& t : tiles) {
    EXPECT_LT(t.shift_px.norm(), 0.1) << t.centre.transpose();
    EXPECT_LT(t.mean_abs_difference, 3.0) << t.centre.transpose();
  }

  // The main job and the honest single-frame protocol find the mosaic where they look.
  const fs::path layout_drive =
      root / "raw_data" / pipelineData().drive.parent_path().filename() / drive;
  r = runPidloc("run --quiet --sequence " + layout_drive.string() + " --model " +
                pipelineData().model.string() + " --out " + (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "run" / "fused.txt"));
  r = runPidloc("eval --model " + pipelineData().model.string() + " --data " + root.string() +
                " --split test1 --tiles around-start --max-frames 4 --json " +
                (dir / "eval.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json m = nlohmann::json::parse(readTextFile(dir / "eval.json"));
  EXPECT_EQ(m["samples"], 4);
  EXPECT_EQ(m["tiles"], "around-start");

  // A second mosaic does not overwrite the first unless asked.
  r = runPidloc("mosaic --quiet --data " + root.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(drive + ".tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
}

TEST(MosaicCommand, ATileWithoutItsOxtsPacketIsNamed) {
  ScratchDir dir;
  const fs::path root = dir / "layout";
  const std::string date = pipelineData().drive.parent_path().filename().string();
  const std::string drive = pipelineData().drive.filename().string();
  fs::create_directories(root / "satmap" / date);
  fs::copy(pipelineData().root / "data" / "satmap" / date / drive, root / "satmap" / date / drive);
  fs::create_symlink(pipelineData().root / "data" / "raw_data", root / "raw_data");
  fs::copy_file(root / "satmap" / date / drive / "0000000000.png",
                root / "satmap" / date / drive / "0000009999.png");
  const auto r = runPidloc("mosaic --quiet --data " + root.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("0000009999.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("OXTS packet"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root / "satellite" / (drive + ".tif")));
}

}  // namespace
}  // namespace pidloc
