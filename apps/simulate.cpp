// pidloc simulate: writes a synthetic drive in the real KITTI layouts, with satellite imagery.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <optional>

#include "apps/count_validator.h"
#include "apps/subcommands.h"
#include "pidloc/io/config_reader.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/progress_bar.h"
#include "pidloc/io/trajectory.h"
#include "pidloc/sim/procedural_route.h"
#include "pidloc/sim/simulator.h"

namespace pidloc::apps {
namespace {
namespace fs = std::filesystem;

struct SimulateOptions {
  fs::path out, trajectory, times, config;
  std::size_t frames = 200;
  std::uint64_t seed = 1;
  std::size_t start = 0;
  int same_area_drives = -1, cross_area_drives = -1;  // -1: from the config
  bool procedural = false;
  std::optional<double> heading_deg;  // overrides initial_heading_deg
};

// The YAML keys of configs/simulate.yaml, each with its range; unknown keys are errors.
sim::SimulationConfig readConfig(const fs::path& path) {
  sim::SimulationConfig c;
  ConfigFile file = path.empty() ? ConfigFile::empty() : ConfigFile::load(path);
  ConfigSection root = file.root();
  c.date = root.text("date", c.date);
  c.initial_heading_deg = root.number("initial_heading_deg", c.initial_heading_deg, -180.0, 180.0);
  c.same_area_drives = int(root.integer("same_area_drives", c.same_area_drives, 0, 100));
  c.cross_area_drives = int(root.integer("cross_area_drives", c.cross_area_drives, 0, 100));
  c.test_fraction = root.number("test_fraction", c.test_fraction, 0.05, 0.5);
  ConfigSection origin = root.section("origin");
  c.origin.lat = origin.number("lat", c.origin.lat, -85.0, 85.0);
  c.origin.lon = origin.number("lon", c.origin.lon, -180.0, 180.0);
  c.origin.alt = origin.number("alt", c.origin.alt, -500.0, 9000.0);
  ConfigSection camera = root.section("camera");
  c.image_size.width = int(camera.integer("width", c.image_size.width, 16, 8192));
  c.image_size.height = int(camera.integer("height", c.image_size.height, 16, 8192));
  c.camera.noise_sigma = camera.number("noise_sigma", c.camera.noise_sigma, 0.0, 50.0);
  c.camera.shadows = camera.flag("shadows", c.camera.shadows);
  ConfigSection lidar = root.section("lidar");
  c.lidar.beams = int(lidar.integer("beams", c.lidar.beams, 1, 256));
  c.lidar.azimuth_steps = int(lidar.integer("azimuth_steps", c.lidar.azimuth_steps, 16, 10000));
  c.lidar.elevation_max_deg =
      lidar.number("elevation_max_deg", c.lidar.elevation_max_deg, -90.0, 90.0);
  c.lidar.elevation_min_deg =
      lidar.number("elevation_min_deg", c.lidar.elevation_min_deg, -90.0, 90.0);
  c.lidar.max_range = lidar.number("max_range", c.lidar.max_range, 1.0, 1000.0);
  c.lidar.range_noise = lidar.number("range_noise", c.lidar.range_noise, 0.0, 1.0);
  c.lidar.dropout = lidar.number("dropout", c.lidar.dropout, 0.0, 0.9);
  ConfigSection satellite = root.section("satellite");
  c.satellite_metres_per_pixel =
      satellite.number("metres_per_pixel", c.satellite_metres_per_pixel, 0.02, 5.0);
  c.tile_size = int(satellite.integer("tile_size", c.tile_size, 32, 4096));
  c.start_reach_m = satellite.number("start_reach_m", c.start_reach_m, 0.0, 500.0);
  c.dem_metres_per_pixel =
      satellite.number("dem_metres_per_pixel", c.dem_metres_per_pixel, 0.1, 100.0);
  c.dem_error_m = satellite.number("dem_error_m", c.dem_error_m, 0.0, 100.0);
  ConfigSection ground = root.section("ground");
  c.ground.resolution = ground.number("resolution", c.ground.resolution, 0.02, 1.0);
  c.ground.margin = ground.number("margin", c.ground.margin, 10.0, 500.0);
  file.finish();
  if (c.lidar.elevation_min_deg >= c.lidar.elevation_max_deg) {
    throw DataError(path.string(), "key 'lidar.elevation_min_deg'",
                    "a value below lidar.elevation_max_deg");
  }
  return c;
}

void run(const SimulateOptions& options) {
  if (options.procedural && (!options.trajectory.empty() || !options.times.empty())) {
    throw std::invalid_argument(
        "--procedural drives its own route: it takes no --trajectory or --times");
  }
  sim::SimulationConfig config = readConfig(options.config);
  config.frames = options.frames;
  config.seed = options.seed;
  config.start = options.start;
  if (options.heading_deg) config.initial_heading_deg = *options.heading_deg;
  if (options.same_area_drives >= 0) config.same_area_drives = options.same_area_drives;
  if (options.cross_area_drives >= 0) config.cross_area_drives = options.cross_area_drives;

  Trajectory trajectory;
  std::vector<double> times;
  fs::path source = options.trajectory;
  std::error_code ec;
  if (source.empty() && !options.procedural) {
    source = PIDLOC_DEFAULT_TRAJECTORY;
    if (!fs::exists(source, ec)) {
      spdlog::warn("no --trajectory given and {} is not here: using a procedural route",
                   source.string());
      source.clear();
    }
  }
  if (source.empty()) {
    trajectory = sim::proceduralRoute(config.start + config.frames, config.seed);
    times = trajectory.stamps;
  } else {
    trajectory = readTrajectory(source, TrajectoryFormat::kKitti);
    // KITTI keeps times.txt in times/XX.txt beside poses/XX.txt (or next to the file).
    fs::path times_file = options.times;
    if (times_file.empty()) {
      for (const fs::path& candidate :
           {source.parent_path().parent_path() / "times" / source.filename(),
            source.parent_path() / "times.txt"}) {
        if (fs::is_regular_file(candidate, ec)) {
          times_file = candidate;
          break;
        }
      }
    }
    if (!times_file.empty()) {
      times = readTimes(times_file);
      spdlog::info("frame times from {}", times_file.string());
    } else {
      spdlog::warn("no times.txt found for {}: frames are taken 0.1 s apart", source.string());
    }
    if (!times.empty() && times.size() != trajectory.size()) {
      throw DataError(
          times_file.string(), "",
          fmt::format("{} times, one per pose of {}", trajectory.size(), source.string()),
          std::to_string(times.size()));
    }
  }
  const int drives = config.same_area_drives + config.cross_area_drives;
  ProgressBar bar("simulate", config.frames * std::size_t(std::max(drives, 0)), "frames");
  const sim::SimulationSummary summary = sim::simulate(
      trajectory, times, config, options.out, [&](std::size_t, std::size_t) { bar.advance(); });
  bar.finish();
  fmt::print(
      "simulated {} frames in {} drive(s) along {} in {:.1f} s ({:.3f} s per frame); written to "
      "{}\n",
      summary.frames, summary.drives.size(),
      source.empty() ? "a procedural route" : source.string(), summary.seconds,
      summary.seconds / std::max<std::size_t>(1, summary.frames), options.out.string());
  for (const std::string& drive : summary.drives) {
    fmt::print("  {}\n", (options.out / "raw_data" / config.date / drive).string());
  }
}
}  // namespace

CLI::App* registerSimulate(CLI::App& program) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* app = program.add_subcommand(
      "simulate",
      "Write a synthetic drive (KITTI raw layout, satellite GeoTIFF and tiles, splits)");
  app->add_option("--out", options->out, "Output folder (new or empty)")->required();
  app->add_option("--frames", options->frames, "Frames per drive")->check(wholeNumber(1, 100000));
  app->add_option("--seed", options->seed, "World and noise seed")->check(wholeNumber());
  app->add_option("--trajectory", options->trajectory,
                  "KITTI poses file to drive along (default: KITTI 00 from shared/data)")
      ->check(CLI::ExistingFile);
  app->add_option("--times", options->times,
                  "times.txt for the trajectory (default: found beside it)")
      ->check(CLI::ExistingFile);
  app->add_flag("--procedural", options->procedural,
                "Drive a procedural route instead of a KITTI trajectory");
  app->add_option("--start", options->start, "First trajectory frame to use")->check(wholeNumber());
  app->add_option("--heading", options->heading_deg,
                  "Heading of drive 1's first frame, degrees counter-clockwise from East (the "
                  "other drives draw theirs); overrides initial_heading_deg")
      ->check(CLI::Range(-180.0, 180.0));
  app->add_option("--same-area-drives", options->same_area_drives, "Drives in the training area")
      ->check(CLI::Range(0, 100));
  app->add_option("--cross-area-drives", options->cross_area_drives,
                  "Drives in unseen areas (test2)")
      ->check(CLI::Range(0, 100));
  app->add_option("--config", options->config, "YAML configuration (configs/simulate.yaml)")
      ->check(CLI::ExistingFile);
  app->callback([options] { run(*options); });
  return app;
}

}  // namespace pidloc::apps
