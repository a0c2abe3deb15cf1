#include "pidloc/io/oxts.h"

#include "pidloc/io/text.h"
#include "pidloc/io/timestamps.h"
#include "test_support.h"

namespace pidloc {
namespace {
using testing::expectDataError;
using testing::rawDrive;
using testing::ScratchDir;

const std::filesystem::path kPacket = "oxts/data/0000000000.txt";

TEST(Oxts, ReadsAllThirtyFieldsOfTheRealPacket) {
  const OxtsPacket p = readOxtsPacket(rawDrive() / kPacket);
  EXPECT_EQ(p.lat, 49.015003823272);
  EXPECT_EQ(p.lon, 8.4342971002335);
  EXPECT_EQ(p.alt, 116.43032836914);
  EXPECT_EQ(p.roll, 0.035752);
  EXPECT_EQ(p.pitch, 0.00903);
  EXPECT_EQ(p.yaw, -2.6087069803847);
  EXPECT_EQ(p.vf, 13.172716663769);
  EXPECT_EQ(p.az, 10.209865300506);  // gravity on the z accelerometer
  EXPECT_EQ(p.wu, -0.018809330937153);
  EXPECT_EQ(p.vel_accuracy, 0.012727922061358);
  EXPECT_EQ(p.navstat, 4);
  EXPECT_EQ(p.numsats, 11);
  EXPECT_EQ(p.posmode, 6);
  EXPECT_EQ(p.velmode, 6);
  EXPECT_EQ(p.orimode, 6);
  EXPECT_EQ(oxtsFieldNames().size(), 30u);
}

TEST(Oxts, FormatRoundTripsExactly) {
  const OxtsPacket p = readOxtsPacket(rawDrive() / kPacket);
  const OxtsPacket back = parseOxtsPacket(formatOxtsPacket(p), "x");
  EXPECT_EQ(formatOxtsPacket(back), formatOxtsPacket(p));
  EXPECT_EQ(back.lat, p.lat);
  EXPECT_EQ(back.az, p.az);
}

TEST(Oxts, RealDataFormatMatchesAndWrittenOneReadsBack) {
  EXPECT_NO_THROW(checkOxtsDataFormat(rawDrive() / "oxts" / "dataformat.txt"));
  ScratchDir dir;
  writeOxtsDataFormat(dir / "dataformat.txt");
  EXPECT_EQ(readTextFile(dir / "dataformat.txt"),
            readTextFile(rawDrive() / "oxts" / "dataformat.txt"));
}

TEST(Oxts, DamagedPacketsAreErrors) {
  std::string text = readTextFile(rawDrive() / kPacket);
  const std::string missing_last = text.substr(0, text.find_last_of(' '));
  expectDataError([&] { parseOxtsPacket(missing_last, "p.txt"); },
                  {"p.txt", "line 1", "30 OXTS values", "29"});
  std::string bad = text;
  bad.replace(0, 2, "xx");
  expectDataError([&] { parseOxtsPacket(bad, "p.txt"); }, {"field 'lat'", "a number"});
  expectDataError([&] { parseOxtsPacket("", "p.txt"); }, {"one line"});
  std::string far = text;
  far.replace(0, 2, "99");
  expectDataError([&] { parseOxtsPacket(far, "p.txt"); }, {"latitude in [-90, 90]"});
}

// Values no car on a road reads are refused by name, not carried into an infinite pose.
TEST(Oxts, PhysicallyImpossibleValuesAreErrors) {
  const OxtsPacket real = readOxtsPacket(rawDrive() / kPacket);
  auto with = [&](auto change) {
    OxtsPacket p = real;
    change(p);
    return formatOxtsPacket(p);
  };
  expectDataError([&] { parseOxtsPacket(with([](OxtsPacket& p) { p.alt = 1e300; }), "p.txt"); },
                  {"p.txt", "field 'alt'", "an altitude in [-1000, 10000] m", "1e+300"});
  expectDataError([&] { parseOxtsPacket(with([](OxtsPacket& p) { p.vf = 250.0; }), "p.txt"); },
                  {"field 'vf'", "a speed within 100 m/s", "250"});
  expectDataError([&] { parseOxtsPacket(with([](OxtsPacket& p) { p.yaw = 7.0; }), "p.txt"); },
                  {"field 'yaw'", "an angle"});
  expectDataError([&] { parseOxtsPacket(with([](OxtsPacket& p) { p.az = -1e5; }), "p.txt"); },
                  {"field 'az'", "an acceleration"});
  expectDataError([&] { parseOxtsPacket(with([](OxtsPacket& p) { p.wu = 50.0; }), "p.txt"); },
                  {"field 'wu'", "an angular rate"});
  // A status field far beyond an int (a fuzzer's find: the cast was undefined).
  std::string status = formatOxtsPacket(real);
  status.replace(status.rfind(' ') + 1, std::string::npos, "-1.17272e+10");
  expectDataError([&] { parseOxtsPacket(status, "p.txt"); }, {"field 'orimode'", "an integer"});
  // The real packet and a car at motorway speed read as they are.
  EXPECT_DOUBLE_EQ(parseOxtsPacket(with([](OxtsPacket& p) { p.vf = 40.0; }), "p.txt").vf, 40.0);
}

TEST(Timestamps, ReadsTheRealFiles) {
  const auto oxts = readTimestamps(rawDrive() / "oxts" / "timestamps.txt");
  EXPECT_EQ(oxts.size(), 108u);
  EXPECT_EQ(formatTimestamp(oxts.front()), "2011-09-26 13:02:25.964389445");
  for (const char* file : {"velodyne_points/timestamps.txt", "velodyne_points/timestamps_start.txt",
                           "velodyne_points/timestamps_end.txt", "image_02/timestamps.txt"}) {
    const auto stamps = readTimestamps(rawDrive() / file);
    EXPECT_EQ(stamps.size(), 108u) << file;
    // 10 Hz, give or take the jitter of a real recording.
    const double dt = (stamps.back().seconds() - stamps.front().seconds()) / (stamps.size() - 1);
    EXPECT_NEAR(dt, 0.1037, 0.002) << file;
  }
}

TEST(Timestamps, ParsesKnownEpochAndRejectsGarbage) {
  const Timestamp t = parseTimestamp("1970-01-02 00:00:01.5", "t", "line 1");
  EXPECT_EQ(t.unix_seconds, 86401);
  EXPECT_EQ(t.nanoseconds, 500000000);
  EXPECT_EQ(parseTimestamp("2011-09-26 13:02:25.964389445", "t", "").unix_seconds, 1317042145);
  expectDataError([] { parseTimestamp("2011-13-26 13:02:25.1", "t.txt", "line 4"); },
                  {"t.txt", "line 4", "[1, 12]"});
  expectDataError([] { parseTimestamps("2011-09-26 13:02\n", "t.txt"); }, {"line 1", "YYYY-MM-DD"});
  expectDataError(
      [] { parseTimestamps("2011-09-26 13:02:25.5\n2011-09-26 13:02:25.4\n", "t.txt"); },
      {"t.txt", "line 2", "increasing timestamps"});
  // A repeated stamp is refused as well, naming its line.
  expectDataError(
      [] {
        parseTimestamps("2011-09-26 13:02:25.4\n2011-09-26 13:02:25.5\n2011-09-26 13:02:25.5\n",
                        "t.txt");
      },
      {"t.txt", "line 3", "increasing timestamps", "13:02:25.500000000 after"});
}

}  // namespace
}  // namespace pidloc
