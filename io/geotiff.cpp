#include "pidloc/io/geotiff.h"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "pidloc/io/data_error.h"

namespace pidloc::geotiff {
namespace {
void closeDataset(GDALDataset* dataset) {
  GDALClose(dataset);
}

std::string localOrthographicWkt(const GeodeticPoint& origin) {
  OGRSpatialReference srs;
  const std::string proj = fmt::format(
      "+proj=ortho +lat_0={:.12f} +lon_0={:.12f} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs",
      origin.lat, origin.lon);
  if (srs.importFromProj4(proj.c_str()) != OGRERR_NONE) {
    throw std::runtime_error("cannot build the local orthographic projection " + proj);
  }
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  std::string out = wkt ? wkt : "";
  CPLFree(wkt);
  return out;
}

std::optional<double> metadataNumber(GDALDataset* dataset, const char* key) {
  const char* value = dataset->GetMetadataItem(key);
  if (!value) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(value, &end);
  if (end == value || !std::isfinite(v)) return std::nullopt;
  return v;
}
}  // namespace

void registerGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

std::string lastGdalError() {
  const char* message = CPLGetLastErrorMsg();
  return message && *message ? message : "no further detail from GDAL";
}

Dataset openReadOnly(const std::filesystem::path& path) {
  registerGdal();
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw DataError(name, "", "a GeoTIFF file", "no such file");
  GDALDataset* raw = static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly));
  if (!raw) throw DataError(name, "", "a raster GDAL can open (GeoTIFF)", lastGdalError());
  return {raw, closeDataset};
}

Dataset create(const std::filesystem::path& path, const std::filesystem::path& temporary, int width,
               int height, int bands, int gdal_type, const char* photometric) {
  registerGdal();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) throw std::runtime_error("GDAL has no GTiff driver");
  char** options = nullptr;
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  options = CSLSetNameValue(options, "TILED", "YES");
  if (photometric && *photometric) options = CSLSetNameValue(options, "PHOTOMETRIC", photometric);
  GDALDataset* raw = driver->Create(temporary.string().c_str(), width, height, bands,
                                    static_cast<GDALDataType>(gdal_type), options);
  CSLDestroy(options);
  if (!raw) throw DataError(path.string(), "", "a GeoTIFF GDAL can create", lastGdalError());
  return {raw, closeDataset};
}

NorthUp northUpGeoreference(GDALDataset* dataset, const std::string& name) {
  double gt[6];
  if (dataset->GetGeoTransform(gt) != CE_None) {
    throw DataError(name, "geotransform", "a georeferenced raster", "no geotransform");
  }
  // NaN passes every comparison below, and would become a pixel index later.
  if (!std::all_of(gt, gt + 6, [](double v) { return std::isfinite(v); })) {
    throw DataError(
        name, "geotransform", "finite numbers",
        fmt::format("[{}, {}, {}, {}, {}, {}]", gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]));
  }
  if (gt[2] != 0.0 || gt[4] != 0.0 || gt[1] <= 0.0 || gt[5] >= 0.0) {
    throw DataError(
        name, "geotransform", "a north-up raster (no rotation, x east, y south)",
        fmt::format("[{}, {}, {}, {}, {}, {}]", gt[0], gt[1], gt[2], gt[3], gt[4], gt[5]));
  }
  if (std::abs(gt[1] + gt[5]) > 1e-9 * gt[1]) {
    throw DataError(name, "geotransform", "square pixels", fmt::format("{} x {} m", gt[1], -gt[5]));
  }
  // Pixel coordinates are computed in doubles from the corner: a corner more than 1e9 pixels
  // from the frame's origin leaves a pixel below their rounding (tiles found inside the raster
  // and read outside it). Map frames are a few hundred kilometres wide at most.
  constexpr double kMaxCornerPixels = 1e9;
  if (std::max(std::abs(gt[0]), std::abs(gt[3])) / gt[1] > kMaxCornerPixels) {
    throw DataError(
        name, "geotransform",
        fmt::format("a corner within {:g} pixels of the map frame's origin", kMaxCornerPixels),
        fmt::format("({}, {}) at {} per pixel", gt[0], gt[3], gt[1]));
  }
  return {{gt[0], gt[3]}, gt[1]};
}

void georeference(GDALDataset* dataset, const GeodeticPoint& origin, double metres_per_pixel,
                  const Eigen::Vector2d& top_left) {
  double gt[6] = {top_left.x(), metres_per_pixel, 0.0, top_left.y(), 0.0, -metres_per_pixel};
  dataset->SetGeoTransform(gt);
  dataset->SetProjection(localOrthographicWkt(origin).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_LAT", fmt::format("{:.12f}", origin.lat).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_LON", fmt::format("{:.12f}", origin.lon).c_str());
  dataset->SetMetadataItem("PIDLOC_ORIGIN_ALT", fmt::format("{:.6f}", origin.alt).c_str());
}

std::optional<GeodeticPoint> originOf(GDALDataset* dataset) {
  const auto lat = metadataNumber(dataset, "PIDLOC_ORIGIN_LAT");
  const auto lon = metadataNumber(dataset, "PIDLOC_ORIGIN_LON");
  const auto alt = metadataNumber(dataset, "PIDLOC_ORIGIN_ALT");
  if (!lat || !lon) return std::nullopt;
  return GeodeticPoint{*lat, *lon, alt.value_or(0.0)};
}

std::optional<GeodeticPoint> mapFrameOriginOf(GDALDataset* dataset) {
  const std::optional<GeodeticPoint> origin = originOf(dataset);
  if (!origin) return std::nullopt;
  const OGRSpatialReference* srs = dataset->GetSpatialRef();
  if (!srs || srs->IsEmpty()) return origin;
  OGRSpatialReference frame;
  frame.importFromWkt(localOrthographicWkt(*origin).c_str());
  if (!srs->IsSame(&frame)) return std::nullopt;
  return origin;
}

std::string crsName(GDALDataset* dataset) {
  const OGRSpatialReference* srs = dataset->GetSpatialRef();
  if (!srs || srs->IsEmpty()) return "none";
  if (const std::optional<GeodeticPoint> origin = mapFrameOriginOf(dataset)) {
    return fmt::format("pidloc's map frame at ({:.7f}, {:.7f})", origin->lat, origin->lon);
  }
  const char* authority = srs->GetAuthorityName(nullptr);
  const char* code = srs->GetAuthorityCode(nullptr);
  if (authority && code) return fmt::format("{}:{}", authority, code);
  const char* name = srs->GetName();
  return name && *name ? name : "an unnamed CRS";
}

namespace {
// The raster's centre in its own CRS, through its geotransform.
Eigen::Vector2d rasterCentre(GDALDataset* dataset) {
  double gt[6];
  dataset->GetGeoTransform(gt);
  const double u = dataset->GetRasterXSize() / 2.0, v = dataset->GetRasterYSize() / 2.0;
  return {gt[0] + u * gt[1] + v * gt[2], gt[3] + u * gt[4] + v * gt[5]};
}

// Fails, naming the file and its CRS, unless PROJ has a way from the raster's CRS into the map
// frame that works at the raster's centre (a transformation can be built and still fail on
// points, e.g. for a datum grid that is not installed).
void requireTransformable(GDALDataset* source, const std::string& name,
                          const OGRSpatialReference& target) {
  const OGRSpatialReference* srs = source->GetSpatialRef();
  if (!srs || srs->IsEmpty()) {
    throw DataError(name, "CRS",
                    "a raster with a coordinate reference system (or pidloc's PIDLOC_ORIGIN_* "
                    "metadata, as `pidloc simulate` and `pidloc mosaic` write it)",
                    "none");
  }
  CPLErrorReset();
  std::unique_ptr<OGRCoordinateTransformation> transform(
      OGRCreateCoordinateTransformation(srs, &target));
  Eigen::Vector2d centre = rasterCentre(source);
  if (!transform || !transform->Transform(1, &centre.x(), &centre.y()) || !centre.allFinite()) {
    throw DataError(name, "CRS " + crsName(source),
                    "a CRS that PROJ can transform into the map frame (the local orthographic "
                    "projection at the drive's origin)",
                    lastGdalError());
  }
}
}  // namespace

Dataset warpIntoMapFrame(GDALDataset* source, const std::string& name, const WarpRequest& request) {
  registerGdal();
  double gt[6];
  if (source->GetGeoTransform(gt) != CE_None) {
    throw DataError(name, "geotransform", "a georeferenced raster (a geotransform and a CRS)",
                    "no geotransform");
  }
  const std::string wkt = localOrthographicWkt(request.origin);
  OGRSpatialReference target;
  target.importFromWkt(wkt.c_str());
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  requireTransformable(source, name, target);

  // gdalwarp's own options, so that the warp is the one a user would run by hand.
  std::vector<std::string> args = {"-of", request.format, "-t_srs", wkt, "-r", "bilinear",
                                   // transforms exact to 0.05 px where GDAL interpolates them
                                   "-et", "0.05"};
  if (request.metres_per_pixel > 0.0) {
    const std::string side = fmt::format("{:.17g}", request.metres_per_pixel);
    args.insert(args.end(), {"-tr", side, side, "-tap"});
  }
  // Heights keep their vertical datum here: ElevationMap converts them itself, refusing PROJ's
  // "ballpark" (grid-less, silently zero) conversion and saying what it did.
  if (request.float_heights) {
    args.insert(args.end(), {"-ot", "Float32", "-dstnodata", "nan", "-novshift"});
  }
  char** argv = nullptr;
  for (const std::string& a : args) argv = CSLAddString(argv, a.c_str());
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(argv, nullptr);
  CSLDestroy(argv);
  if (!options) throw std::runtime_error("gdalwarp refused pidloc's options: " + lastGdalError());
  GDALDatasetH input = GDALDataset::ToHandle(source);
  int usage_error = 0;
  CPLErrorReset();
  GDALDatasetH warped = GDALWarp("", nullptr, 1, &input, options, &usage_error);
  GDALWarpAppOptionsFree(options);
  if (!warped) {
    throw DataError(name, "warp from " + crsName(source) + " into the map frame",
                    "a raster GDAL's warper can resample", lastGdalError());
  }
  return {GDALDataset::FromHandle(warped), closeDataset};
}

}  // namespace pidloc::geotiff
