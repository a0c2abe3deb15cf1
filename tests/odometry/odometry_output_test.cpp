#include "pidloc/frontend/odometry/odometry_output.h"

#include <gtest/gtest.h>

#include "pidloc/io/data_error.h"
#include "tests/support/scratch_dir.h"

namespace pidloc::odometry {
namespace {
using pidloc::testing::ScratchDir;

TEST(Covariances, RoundTripThroughTheFile) {
  OdometryFrame a, b;
  Matrix6d m = Matrix6d::Random();
  a.covariance = m * m.transpose() * 1e-4 + Matrix6d::Identity() * 1e-6;
  a.flags = kOdometryInitial;
  b.flags = kOdometryFailed | kOdometryDegenerate;
  const ScratchDir dir;
  const std::filesystem::path path = dir / "covariances.txt";
  writeCovariances(path, {a, b});
  const std::vector<FrameCovariance> read = readCovariances(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].flags, 4u);
  EXPECT_EQ(read[1].flags, 3u);
  EXPECT_LT((read[0].covariance - a.covariance).norm(), 1e-9 * a.covariance.norm());
  EXPECT_TRUE(read[1].covariance.isApprox(b.covariance));
  EXPECT_EQ(formatCovarianceLine(b).substr(0, 4), "3 1 ");
}

TEST(Covariances, ABadLineIsNamed) {
  try {
    parseCovariances("0 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n9 1 2\n", "cov.txt");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(e.place(), "line 2");
  }
}

}  // namespace
}  // namespace pidloc::odometry
