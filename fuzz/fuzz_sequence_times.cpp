// libFuzzer target: the timestamps of a KITTI raw drive and their association with its scans and
// OXTS packets (io/kitti_sequences.cpp through Sequence::open): velodyne_points/timestamps.txt
// parsed, one per scan, scans numbered without gaps, oxts/timestamps.txt (when there is one) each
// within 0.05 s of its scan. The input is split at its first two NUL bytes:
//   VELODYNE_TIMESTAMPS [\0 OXTS_TIMESTAMPS [\0 SCAN_NAMES]]
// No OXTS part: the drive has no oxts/timestamps.txt. No names part: the scans are
// 0000000000.bin ... one per non-blank line of the first part (1 to 64); with one, each line of
// it (letters, digits and '_' kept, at most 24) names a scan. The rest of the drive is real and
// fixed: the calibration, dataformat.txt and the first OXTS packet of drive 0001 (one copy per
// frame), from the folder PIDLOC_FUZZ_KITTI_RAW names (scripts/fuzz.sh sets it). The drive is
// one per process (on /dev/shm when there is one); each input rewrites its two timestamp files
// and adds or removes scans. An opened drive must keep the promise the check makes: as many
// increasing times as scans, and every OXTS time within 0.05 s of its scan's.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/scratch_folder.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/sequence.h"
#include "pidloc/io/text.h"
#include "pidloc/io/timestamps.h"

namespace fs = std::filesystem;
using pidloc::fuzz::makeScratchFolder;
using pidloc::fuzz::writeScratchFile;

namespace {
constexpr std::size_t kMaxFrames = 64;
constexpr std::size_t kMaxNameLength = 24;

fs::path drive;
std::set<std::string> scans_on_disk;  // stems in velodyne_points/data

void makeDrive() {
  const char* raw = std::getenv("PIDLOC_FUZZ_KITTI_RAW");
  if (!raw) {
    std::fprintf(stderr,
                 "PIDLOC_FUZZ_KITTI_RAW must name a KITTI raw date folder "
                 "(../shared/data/kitti_raw_sample/2011_09_26)\n");
    std::abort();
  }
  const fs::path date_in = raw, drive_in = date_in / "2011_09_26_drive_0001_sync";
  const fs::path date = makeScratchFolder("pidloc_fuzz_sequence_times.") / "2011_09_26";
  drive = date / "2011_09_26_drive_0001_sync";
  fs::create_directories(drive / "velodyne_points" / "data");
  fs::create_directories(drive / "oxts" / "data");
  for (const char* f : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"})
    fs::copy_file(date_in / f, date / f);
  fs::copy_file(drive_in / "oxts" / "dataformat.txt", drive / "oxts" / "dataformat.txt");
  for (std::size_t i = 0; i < kMaxFrames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%010zu.txt", i);
    fs::copy_file(drive_in / "oxts" / "data" / "0000000000.txt", drive / "oxts" / "data" / name);
  }
}

// The part of `text` up to the next NUL (all of it when there is none), and what follows it.
std::string_view nextPart(std::string_view* text, bool* found) {
  const std::size_t nul = text->find('\0');
  *found = nul != std::string_view::npos;
  const std::string_view part = text->substr(0, nul);
  *text = *found ? text->substr(nul + 1) : std::string_view();
  return part;
}

std::set<std::string> scanStems(std::string_view velodyne, const std::string_view* names) {
  std::set<std::string> stems;
  if (names) {
    for (const pidloc::TextLine& line : pidloc::splitLines(*names)) {
      std::string stem;
      for (char c : line.text) {
        const bool keep =
            (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        if (keep && stem.size() < kMaxNameLength) stem += c;
      }
      if (!stem.empty() && stems.size() < kMaxFrames) stems.insert(stem);
    }
    return stems;
  }
  std::size_t lines = 0;
  for (const pidloc::TextLine& line : pidloc::splitLines(velodyne))
    if (!pidloc::isBlank(line.text)) ++lines;
  lines = std::clamp<std::size_t>(lines, 1, kMaxFrames);
  for (std::size_t i = 0; i < lines; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%010zu", i);
    stems.insert(name);
  }
  return stems;
}

void syncScans(const std::set<std::string>& wanted) {
  const fs::path data = drive / "velodyne_points" / "data";
  for (auto it = scans_on_disk.begin(); it != scans_on_disk.end();) {
    if (wanted.count(*it)) {
      ++it;
      continue;
    }
    fs::remove(data / (*it + ".bin"));
    it = scans_on_disk.erase(it);
  }
  for (const std::string& stem : wanted) {
    if (scans_on_disk.insert(stem).second) writeScratchFile(data / (stem + ".bin"), "");
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  makeDrive();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  bool has_oxts = false, has_names = false;
  const std::string_view velodyne = nextPart(&rest, &has_oxts);
  const std::string_view oxts = nextPart(&rest, &has_names);
  const std::string_view names = rest;

  writeScratchFile(drive / "velodyne_points" / "timestamps.txt", velodyne);
  const fs::path oxts_file = drive / "oxts" / "timestamps.txt";
  if (has_oxts) {
    writeScratchFile(oxts_file, oxts);
  } else {
    std::error_code ec;
    fs::remove(oxts_file, ec);
  }
  syncScans(scanStems(velodyne, has_names ? &names : nullptr));

  try {
    const auto sequence = pidloc::Sequence::open(drive);
    const std::size_t n = sequence->size();
    if (n == 0 || n != scans_on_disk.size() || sequence->times().size() != n) __builtin_trap();
    if (!sequence->oxts() || sequence->oxts()->size() != n) __builtin_trap();
    if (!sequence->groundTruth() || sequence->groundTruth()->size() != n) __builtin_trap();
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(sequence->time(i))) __builtin_trap();
      if (i > 0 && !(sequence->time(i) > sequence->time(i - 1))) __builtin_trap();
    }
    if (has_oxts) {  // what was accepted must be within the tolerance
      const std::vector<pidloc::Timestamp> stamps = pidloc::parseTimestamps(oxts, "oxts");
      if (stamps.size() < n) __builtin_trap();
      for (std::size_t i = 0; i < n; ++i)
        if (!(std::abs(stamps[i].seconds() - sequence->time(i)) <= 0.05)) __builtin_trap();
    }
  } catch (const pidloc::DataError&) {
  }
  return 0;
}
