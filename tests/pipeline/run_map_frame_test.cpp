// `pidloc run` on maps from elsewhere: the fixture drive's orthophoto and DEM reprojected by
// gdalwarp into UTM 32N without pidloc's metadata run like the native ones; a map that cannot be
// placed, or that misses the drive's start, is refused before the first frame, naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "pidloc/io/satellite_map.h"
#include "pidloc/io/text.h"
#include "pidloc/io/trajectory.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/run_program.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::pipelineData;
using testing::runPidloc;
using testing::ScratchDir;

void gdalwarp(const std::string& args, const fs::path& in, const fs::path& out) {
  const std::string command =
      "gdalwarp -q -nomd " + args + " '" + in.string() + "' '" + out.string() + "' 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

double horizontalRmse(const Trajectory& a, const Trajectory& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum += (a.poses[i].translation() - b.poses[i].translation()).head<2>().squaredNorm();
  }
  return std::sqrt(sum / a.size());
}

TEST(RunOnForeignMaps, AnOrthophotoAndDemInUtmRunLikeTheNativeOnes) {
  ScratchDir dir;
  gdalwarp("-t_srs EPSG:25832 -tr 0.2 0.2 -r bilinear", pipelineData().map, dir / "map_utm.tif");
  gdalwarp("-t_srs EPSG:25832 -tr 1 1 -r bilinear -ot Float32", pipelineData().dem,
           dir / "dem_utm.tif");
  const std::string common = "run --quiet --sequence " + pipelineData().drive.string() +
                             " --model " + pipelineData().model.string();
  auto native = runPidloc(common + " --out " + (dir / "native").string());
  ASSERT_EQ(native.status, 0) << native.output;
  auto utm = runPidloc(common + " --map " + (dir / "map_utm.tif").string() + " --dem " +
                       (dir / "dem_utm.tif").string() + " --out " + (dir / "utm").string());
  ASSERT_EQ(utm.status, 0) << utm.output;
  EXPECT_NE(utm.output.find("warped by GDAL from EPSG:25832"), std::string::npos) << utm.output;

  const nlohmann::json m = nlohmann::json::parse(readTextFile(dir / "utm" / "metrics.json"));
  EXPECT_NE(m["map_frame"]["map"].get<std::string>().find("EPSG:25832"), std::string::npos);
  EXPECT_NE(m["map_frame"]["dem_heights"].get<std::string>().find("no vertical datum"),
            std::string::npos);
  // The drive starts at the fixture map's origin, so both frames share their horizontal axes.
  const double rmse = horizontalRmse(readTrajectory(dir / "native" / "fused.txt"),
                                     readTrajectory(dir / "utm" / "fused.txt"));
  EXPECT_LT(rmse, 0.05);
  EXPECT_NEAR(horizontalRmse(readTrajectory(dir / "native" / "ground_truth.txt"),
                             readTrajectory(dir / "utm" / "ground_truth.txt")),
              0.0, 1e-6);
}

TEST(RunOnForeignMaps, AMapThatCannotBePlacedIsRefusedBeforeTheFirstFrame) {
  ScratchDir dir;
  const std::string common = "run --quiet --sequence " + pipelineData().drive.string() +
                             " --model " + pipelineData().model.string();
  // Georeferenced, but far from the drive: its start's tile is not in it.
  const SatelliteMap fixture = SatelliteMap::open(pipelineData().map);
  SatelliteMap::write(dir / "elsewhere.tif", cv::Mat(700, 700, CV_8UC3, cv::Scalar::all(90)),
                      *fixture.origin(), fixture.metresPerPixel(), {5000.0, 5000.0});
  auto r = runPidloc(common + " --map " + (dir / "elsewhere.tif").string() + " --out " +
                     (dir / "a").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("elsewhere.tif:extent"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the drive's start"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));
  // No georeference at all: an image with no geotransform and no CRS.
  // (BASELINE keeps georeferencing out of the TIFF; without PAM no .aux.xml keeps it either.)
  ASSERT_EQ(std::system(("GDAL_PAM_ENABLED=NO gdal_translate -q -co PROFILE=BASELINE '" +
                         pipelineData().map.string() + "' '" + (dir / "plain.tif").string() +
                         "' 2>/dev/null")
                            .c_str()),
            0);
  r = runPidloc(common + " --map " + (dir / "plain.tif").string() + " --out " +
                (dir / "b").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("plain.tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("geotransform"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
}

}  // namespace
}  // namespace pidloc
