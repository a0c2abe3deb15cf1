#include "pidloc/pipeline/height_source.h"

#include <fmt/format.h>

#include <cmath>

#include "pidloc/io/data_error.h"

namespace pidloc {

HeightSource::HeightSource(const ElevationConfig& config, const ElevationMap& terrain,
                           const SatelliteMap& map, const KeyframeSmoother& smoother)
    : config_(config), terrain_(terrain), smoother_(smoother) {
  if (!map.origin()) return;
  const GeodeticPoint a = terrain.origin();
  const GeodeticPoint b = *map.origin();
  if (std::abs(a.lat - b.lat) > 1e-9 || std::abs(a.lon - b.lon) > 1e-9 ||
      std::abs(a.alt - b.alt) > 1e-3) {
    throw DataError(
        terrain.path().string(), "metadata PIDLOC_ORIGIN_LAT/LON/ALT",
        fmt::format("the satellite map's origin ({:.9f}, {:.9f}, {:.3f})", b.lat, b.lon, b.alt),
        fmt::format("({:.9f}, {:.9f}, {:.3f})", a.lat, a.lon, a.alt));
  }
}

SourceOutput HeightSource::measure(const SourceFrame& frame) {
  attempted_ = false;
  plane_.reset();
  decision_ = GateDecision::kNone;
  SourceOutput out;
  if (frame.index == 0) return out;
  travelled_m_ += frame.travelled_m;
  if (travelled_m_ < config_.interval_m) return out;
  travelled_m_ = 0.0;
  attempted_ = true;
  TerrainPlane plane;
  plane.centre = frame.predicted.translation().head<2>();
  if (const auto z = terrain_.heightAt(plane.centre, &plane.gradient)) {
    plane.height = *z;
    plane_ = plane;
    out.measurements.push_back(smoother_.height(
        Key(frame.index), HeightMeasurement{plane, config_.body_height_m, config_.sigma_m}));
  }
  return out;
}

void HeightSource::decided(const std::vector<UnaryDecision>& decisions, const WindowAfter&) {
  if (!decisions.empty()) decision_ = decisions.front().decision;
}

void HeightSource::record(FusionFrame* out) const {
  out->height_attempted = attempted_;
  out->terrain = plane_;
  out->height_decision = decision_;
}

}  // namespace pidloc
