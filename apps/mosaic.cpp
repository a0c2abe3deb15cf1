// pidloc mosaic: the cross-view KITTI dataset's satmap/ tiles, placed by each frame's OXTS
// packet, merged into one orthophoto per drive (io/satmap_mosaic.h).
//
//   pidloc mosaic --data ROOT [--drive DRIVE]... [--out DIR] [--margin-m M]
//                 [--metres-per-pixel M] [--overwrite] [--quiet]
//
// ROOT is the cross-view layout (io/cross_view.h). Every drive with tiles under
// ROOT/satmap/<date>/<drive>/ (or each --drive named) gets DIR/<drive>.tif, DIR being
// ROOT/satellite by default: pidloc's own GeoTIFF, in the local orthographic projection at the
// drive's first OXTS packet, with its PIDLOC_ORIGIN_* metadata. That is where `pidloc eval
// --tiles around-start`, `pidloc train` and `pidloc run` look for a drive's map, so the honest
// protocol and the main job run on a layout that ships only truth-centred tiles. Each tile
// is centred on its frame's OXTS position; the tiles are 512 px at 0.19583 m (zoom 18 at
// KITTI's latitude, halved, as the cross-view code takes them). The mosaic reaches margin_m
// (default 40 m) beyond the tiles, black there, so that a tile cut around a start 20 m off the
// truth still lies inside the raster. An existing map is kept unless --overwrite is given.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/subcommands.h"
#include "pidloc/io/cross_view.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/image.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/progress_bar.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/satmap_mosaic.h"
#include "pidloc/io/sequence.h"

namespace pidloc::apps {
namespace {
namespace fs = std::filesystem;

struct MosaicOptions {
  fs::path data, out;
  std::vector<std::string> drives;  // empty: every drive with tiles
  double margin_m = 40.0;
  double metres_per_pixel = cross_view::metresPerPixel();
  bool overwrite = false, quiet = false;
};

struct DriveTiles {
  std::string date, drive;
  std::vector<fs::path> tiles;  // satmap/<date>/<drive>/<frame>.png, sorted
};

// The drives of ROOT/satmap/<date>/<drive>/, each with its tiles.
std::vector<DriveTiles> findDrives(const fs::path& root, const std::vector<std::string>& wanted) {
  const fs::path satmap = root / "satmap";
  if (!fs::is_directory(satmap)) {
    throw DataError(satmap.string(), "", "the cross-view layout's satmap/<date>/<drive>/ tiles",
                    "no such folder");
  }
  std::vector<DriveTiles> drives;
  std::vector<fs::path> dates;
  for (const fs::directory_entry& d : fs::directory_iterator(satmap)) {
    if (d.is_directory()) dates.push_back(d.path());
  }
  std::sort(dates.begin(), dates.end());
  for (const fs::path& date : dates) {
    std::vector<fs::path> folders;
    for (const fs::directory_entry& d : fs::directory_iterator(date)) {
      if (d.is_directory()) folders.push_back(d.path());
    }
    std::sort(folders.begin(), folders.end());
    for (const fs::path& folder : folders) {
      const std::string name = folder.filename().string();
      if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), name) == wanted.end()) {
        continue;
      }
      drives.push_back({date.filename().string(), name, listFrames(folder, ".png")});
    }
  }
  for (const std::string& name : wanted) {
    if (std::none_of(drives.begin(), drives.end(),
                     [&](const DriveTiles& d) { return d.drive == name; })) {
      throw DataError(satmap.string(), "--drive " + name, "a drive folder with tiles", "none");
    }
  }
  if (drives.empty()) {
    throw DataError(satmap.string(), "", "satmap/<date>/<drive>/*.png tiles", "no drive folder");
  }
  return drives;
}

// One drive's mosaic, written as DIR/<drive>.tif; returns the line the command prints.
std::string mosaicDrive(const CrossViewLayout& layout, const DriveTiles& drive,
                        const MosaicOptions& options, const fs::path& out_dir) {
  const fs::path oxts = layout.rawDrive(drive.date, drive.drive) / "oxts" / "data";
  const OxtsPacket first = readOxtsPacket(listFrames(oxts, ".txt").front());
  const LocalEnuFrame enu({first.lat, first.lon, first.alt});
  std::vector<Eigen::Vector2d> centres;
  for (const fs::path& tile : drive.tiles) {
    const fs::path packet = oxts / (tile.stem().string() + ".txt");
    if (!fs::exists(packet)) {
      throw DataError(tile.string(), "", "the frame's OXTS packet, which places the tile",
                      packet.string() + " does not exist");
    }
    centres.push_back(enu.poseOf(readOxtsPacket(packet)).translation().head<2>());
  }
  const cv::Size size(cross_view::kTileSize, cross_view::kTileSize);
  SatmapMosaic mosaic(centres, size, options.metres_per_pixel, options.margin_m);
  std::optional<ProgressBar> bar;
  if (!options.quiet) bar.emplace("mosaic " + drive.drive, drive.tiles.size(), "tiles");
  for (std::size_t i = 0; i < drive.tiles.size(); ++i) {
    mosaic.add(readImage(drive.tiles[i], size), centres[i]);
    if (bar) bar->advance();
  }
  if (bar) bar->finish();
  const fs::path path = out_dir / (drive.drive + ".tif");
  SatelliteMap::write(path, mosaic.image(), enu.origin(), mosaic.metresPerPixel(),
                      mosaic.topLeft());
  return fmt::format("{}: {} tiles, {}x{} px at {:.5f} m, {:.0f} % covered -> {}\n", drive.drive,
                     drive.tiles.size(), mosaic.image().cols, mosaic.image().rows,
                     mosaic.metresPerPixel(), 100.0 * mosaic.coveredFraction(), path.string());
}

void runMosaic(const MosaicOptions& options) {
  const CrossViewLayout layout(options.data);
  const fs::path out_dir = options.out.empty() ? options.data / "satellite" : options.out;
  const std::vector<DriveTiles> drives = findDrives(options.data, options.drives);
  // Refuse before any work: an existing map is someone's, and is kept.
  for (const DriveTiles& d : drives) {
    const fs::path path = out_dir / (d.drive + ".tif");
    if (!options.overwrite && fs::exists(path)) {
      throw DataError(path.string(), "", "no map yet for this drive (or --overwrite)",
                      "an existing file");
    }
  }
  fs::create_directories(out_dir);
  for (const DriveTiles& d : drives)
    std::fputs(mosaicDrive(layout, d, options, out_dir).c_str(), stdout);
}

}  // namespace

CLI::App* registerMosaic(CLI::App& program) {
  auto options = std::make_shared<MosaicOptions>();
  CLI::App* command = program.add_subcommand(
      "mosaic", "Merges the cross-view dataset's satmap/ tiles into one orthophoto per drive");
  command->add_option("--data", options->data, "cross-view layout root (satmap/, raw_data/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--drive", options->drives, "only these drives (repeatable)");
  command->add_option("--out", options->out, "folder for <drive>.tif (default: ROOT/satellite)");
  command->add_option("--margin-m", options->margin_m, "black border beyond the tiles, metres")
      ->check(CLI::Range(0.0, 1000.0));
  command
      ->add_option("--metres-per-pixel", options->metres_per_pixel,
                   "the tiles' pixel size (default: zoom 18 at KITTI's latitude, halved)")
      ->check(CLI::Range(0.01, 10.0));
  command->add_flag("--overwrite", options->overwrite, "replace existing maps");
  command->add_flag("--quiet", options->quiet, "no progress bar");
  command->callback([options] { runMosaic(*options); });
  return command;
}

}  // namespace pidloc::apps
