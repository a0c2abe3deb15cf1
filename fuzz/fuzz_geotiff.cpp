// libFuzzer target: pidloc's checks on the rasters GDAL opens (io/geotiff.h): SatelliteMap::open
// and ElevationMap::open on arbitrary bytes, then what an opened map promises its callers (the
// tile under its centre, the whole image, heights) on whatever they accepted. GDAL itself is
// fuzzed by OSS-Fuzz; the point here is that pidloc's checks of the geotransform, bands, sample
// types, origin metadata and no-data let nothing through that crashes or is undefined later, and
// that nothing but a DataError comes out. The open path requires a regular file (no /vsimem/),
// so each input is written to one file in a per-process folder (on /dev/shm when there is one).
#include <gdal_priv.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz/scratch_folder.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/elevation_map.h"
#include "pidloc/io/geotiff.h"
#include "pidloc/io/satellite_map.h"

namespace fs = std::filesystem;
using pidloc::fuzz::makeScratchFolder;
using pidloc::fuzz::writeScratchFile;

namespace {

const fs::path& inputFile() {
  static const fs::path file = makeScratchFolder("pidloc_fuzz_geotiff.") / "map.tif";
  return file;
}

void checkSatelliteMap(const fs::path& path) {
  try {
    const pidloc::SatelliteMap map = pidloc::SatelliteMap::open(path);
    const Eigen::Vector2d centre =
        map.topLeft() +
        map.metresPerPixel() * Eigen::Vector2d(map.width() / 2.0, -map.height() / 2.0);
    map.bottomRight();
    for (const int size : {1, 8}) {
      if (!map.covers(centre, size, size)) continue;
      const pidloc::SatelliteTile tile = map.tileAround(centre, size, size);
      if (tile.image.cols != size || tile.image.rows != size || tile.image.type() != CV_8UC3)
        __builtin_trap();
    }
    if (std::int64_t(map.width()) * map.height() <= (1 << 16)) {
      const cv::Mat image = map.image();
      if (image.cols != map.width() || image.rows != map.height() || image.type() != CV_8UC3)
        __builtin_trap();
    }
  } catch (const pidloc::DataError&) {
  }
}

// ElevationMap::open reads the whole raster, up to 2^27 px (it refuses more: a sparse GeoTIFF of
// a few hundred bytes may declare 40000 x 40000 px, which this target found). Rasters above 2^20
// px are left to SatelliteMap, which reads no pixels on opening: at that size every input would
// cost the fuzzer a second of allocation, not a new path.
bool tooSlowToFuzz(const fs::path& path) {
  GDALDataset* raster = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!raster) return false;
  const bool big = std::int64_t(raster->GetRasterXSize()) * raster->GetRasterYSize() > (1 << 20);
  GDALClose(raster);
  return big;
}

void checkElevationMap(const fs::path& path) {
  if (tooSlowToFuzz(path)) return;
  try {
    const pidloc::ElevationMap dem = pidloc::ElevationMap::open(path);
    const double mpp = dem.metresPerPixel();
    const Eigen::Vector2d tl = dem.topLeft();
    Eigen::Vector2d gradient;
    for (const Eigen::Vector2d& p :
         {Eigen::Vector2d(tl + mpp * Eigen::Vector2d(1.0, -1.0)),
          Eigen::Vector2d(tl + mpp * Eigen::Vector2d(2.7, -1.3)), tl, Eigen::Vector2d(0.0, 0.0)}) {
      dem.heightAt(p);
      dem.heightAt(p, &gradient);
    }
  } catch (const pidloc::DataError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  pidloc::geotiff::registerGdal();
  // GeoTIFF only: every check of pidloc's is reachable through one, and GDAL's ~140 other
  // drivers would only spend the fuzzer's time in their own parsers (MEM stays for GDAL's use).
  GDALDriverManager* drivers = GetGDALDriverManager();
  for (int i = drivers->GetDriverCount() - 1; i >= 0; --i) {
    GDALDriver* driver = drivers->GetDriver(i);
    const std::string name = driver->GetDescription();
    if (name != "GTiff" && name != "MEM") {
      drivers->DeregisterDriver(driver);
      delete driver;
    }
  }
  // Nothing written beside the input (.aux.xml), no folder listing per open, little cache.
  CPLSetConfigOption("GDAL_PAM_ENABLED", "NO");
  CPLSetConfigOption("GDAL_DISABLE_READDIR_ON_OPEN", "EMPTY_DIR");
  CPLSetConfigOption("GDAL_CACHEMAX", "64");
  setenv("PROJ_DEBUG", "0", 0);  // PROJ's complaints about fuzzed CRS keys, on every input
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  writeScratchFile(inputFile(), {reinterpret_cast<const char*>(data), size});
  checkSatelliteMap(inputFile());
  checkElevationMap(inputFile());
  return 0;
}
