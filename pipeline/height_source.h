#pragma once
// HeightSource: height from a terrain model. Every elevation.interval_m the DEM's plane at the
// predicted position enters the window as a HeightFactor (the vehicle body_height_m above it).

#include <optional>
#include <vector>

#include "pidloc/io/elevation_map.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/measurement_source.h"

namespace pidloc {

class HeightSource final : public MeasurementSource {
 public:
  // The terrain model must have the satellite map's origin, else DataError. The references
  // must outlive the source.
  HeightSource(const ElevationConfig& config, const ElevationMap& terrain, const SatelliteMap& map,
               const KeyframeSmoother& smoother);

  SourceOutput measure(const SourceFrame& frame) override;
  void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) override;
  void record(FusionFrame* out) const override;

 private:
  ElevationConfig config_;
  const ElevationMap& terrain_;
  const KeyframeSmoother& smoother_;
  double travelled_m_ = 0.0;  // since the last height
  // This frame's.
  bool attempted_ = false;
  std::optional<TerrainPlane> plane_;
  GateDecision decision_ = GateDecision::kNone;
};

}  // namespace pidloc
