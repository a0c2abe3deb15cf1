#pragma once
// How a raster is brought into a run's map frame.
//
// pidloc's map frame is East-North-Up at a geodetic origin; on the ground that is the local
// orthographic projection at the origin (satellite_map.h). The rasters pidloc writes are already
// in it and say so (PIDLOC_ORIGIN_* metadata). Any other raster GDAL reads (GeoTIFF, JPEG2000, a
// VRT mosaic of many files) in any CRS PROJ knows (UTM, Web Mercator, geographic degrees...) is
// warped into it by GDAL's warper, at the request's origin and pixel size: an orthophoto lazily
// (a warped VRT resamples only the windows read), a terrain model at once.

#include "pidloc/io/geodesy.h"

namespace pidloc {

struct MapFrameRequest {
  // The map frame's origin for a raster that does not carry one; a raster that does keeps its
  // own, so that every drive on one pidloc map shares its frame.
  GeodeticPoint origin;
  // The pixel size to resample to (the model's data.tile_metres_per_pixel); 0 keeps the
  // raster's own resolution.
  double metres_per_pixel = 0.0;
};

}  // namespace pidloc
