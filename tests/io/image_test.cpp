#include "pidloc/io/image.h"

#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::ScratchDir;

TEST(Image, WriteThenReadIsLossless) {
  ScratchDir dir;
  cv::Mat image(375, 1242, CV_8UC3);
  cv::randu(image, 0, 255);
  writeImage(dir / "0000000000.png", image);
  const cv::Mat back = readImage(dir / "0000000000.png", cv::Size(1242, 375));
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
}

TEST(Image, FileThatIsNotAnImageIsAnError) {
  ScratchDir dir;
  // A real KITTI text file given where an image is expected.
  std::filesystem::copy_file(testing::rawDrive() / "oxts" / "data" / "0000000000.txt",
                             dir / "fake.png");
  expectDataError([&] { readImage(dir / "fake.png"); }, {"fake.png", "PNG or JPEG image"});
  testing::writeText(dir / "empty.png", "");
  expectDataError([&] { readImage(dir / "empty.png"); }, {"empty.png"});
  expectDataError([&] { readImage(dir / "missing.png"); }, {"missing.png", "no such file"});
}

TEST(Image, WrongSizeIsAnError) {
  ScratchDir dir;
  writeImage(dir / "small.png", cv::Mat(10, 20, CV_8UC3, cv::Scalar(1, 2, 3)));
  expectDataError([&] { readImage(dir / "small.png", cv::Size(1242, 375)); },
                  {"small.png", "1242x375", "20x10"});
}

}  // namespace
}  // namespace pidloc
