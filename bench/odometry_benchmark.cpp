// LiDAR odometry throughput (frames per second) on the six real KITTI scans and on synthetic
// HDL-64E-like scans, serial against TBB, and the correspondence search of the voxel hash map
// against a nanoflann kd-tree rebuilt per frame (the alternative the KISS-ICP paper argues
// against).
//
//   build/bench/odometry_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only
//
// items_per_second of the *Odometry* benchmarks is frames per second (Hz).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nanoflann.hpp>
#include <random>
#include <vector>

#include "pidloc/frontend/odometry/deskew.h"
#include "pidloc/frontend/odometry/lidar_odometry.h"
#include "pidloc/frontend/odometry/preprocessing.h"
#include "pidloc/frontend/odometry/voxel_hash_map.h"
#include "pidloc/io/point_cloud.h"

namespace {
using pidloc::PointCloud;
using pidloc::Pose3;
namespace odo = pidloc::odometry;

const std::vector<PointCloud>& realScans() {
  static const std::vector<PointCloud> scans = [] {
    std::vector<PointCloud> out;
    for (int i = 0; i < 6; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.bin", i);
      out.push_back(pidloc::readVelodyneScan(std::filesystem::path(PIDLOC_SHARED_DATA) /
                                             "kitti_velodyne_scans" / name));
    }
    return out;
  }();
  return scans;
}

// --- A synthetic street for an HDL-64E: 64 beams from +2 to -24.8 deg, 2000 azimuths. -------
struct Box {
  Eigen::Vector3d lo, hi;
};

// Gently undulating ground plus boxes: two rows of buildings with irregular fronts, gaps and
// balconies, parked cars, poles and trees, and a far enclosure so that upward beams hit
// something.
double groundHeight(double x, double y) {
  return 0.05 * std::sin(0.2 * x + 0.3) * std::cos(0.17 * y) + 0.03 * std::sin(0.11 * x - 0.13 * y);
}

std::vector<Box> street() {
  std::vector<Box> boxes;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double x = -150; x < 250; x += 12 + 10 * u(random)) {
    for (double side : {-1.0, 1.0}) {
      const double front = 9 + 4 * u(random), depth = 8 + 6 * u(random);
      const double length = 8 + 6 * u(random), height = 6 + 15 * u(random);
      const double y0 = side * front, y1 = side * (front + depth);
      boxes.push_back({{x, std::min(y0, y1), 0}, {x + length, std::max(y0, y1), height}});
      for (double b = x + 1; b + 1.5 < x + length; b += 3 + 2 * u(random)) {  // balconies
        const double z = 2.5 + (height - 4) * u(random);
        const double yb = side * (front - 0.8);
        boxes.push_back(
            {{b, std::min(yb, side * front), z}, {b + 1.5, std::max(yb, side * front), z + 1}});
      }
    }
  }
  for (double x = -100; x < 200; x += 5 + 6 * u(random)) {
    const double side = u(random) < 0.5 ? -1 : 1;
    boxes.push_back({{x, side * 5.5 - 0.9, 0}, {x + 4.5, side * 5.5 + 0.9, 1.5}});      // car
    boxes.push_back({{x + 2, side * 7.5 - 0.15, 0}, {x + 2.3, side * 7.5 + 0.15, 5}});  // pole
    const double tx = x + 4 * u(random), ty = -side * (7 + u(random));                  // tree
    boxes.push_back({{tx, ty - 0.2, 0}, {tx + 0.4, ty + 0.2, 3}});
    boxes.push_back({{tx - 1, ty - 1.2, 3}, {tx + 1.4, ty + 1.2, 5.5}});
  }
  boxes.push_back({{-400, -400, 60}, {400, 400, 61}});  // a sky dome stand-in
  return boxes;
}

bool hitBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& inv, double* t) {
  double t0 = 0, t1 = *t;
  for (int a = 0; a < 3; ++a) {
    double n = (b.lo[a] - o[a]) * inv[a], f = (b.hi[a] - o[a]) * inv[a];
    if (n > f) std::swap(n, f);
    t0 = std::max(t0, n);
    t1 = std::min(t1, f);
    if (t0 > t1) return false;
  }
  *t = t0;
  return true;
}

std::vector<Eigen::Vector3d> castScan(const std::vector<Box>& scene, const Pose3& pose) {
  constexpr int kBeams = 64, kAzimuths = 2000;
  constexpr double kHeight = 1.73, kMaxRange = 120.0;
  std::mt19937 random(static_cast<unsigned>(pose.translation().x() * 1000));
  std::normal_distribution<double> noise(0.0, 0.02);
  const Eigen::Vector3d origin = pose * Eigen::Vector3d(0, 0, kHeight);
  std::vector<Eigen::Vector3d> points;
  points.reserve(kBeams * kAzimuths);
  for (int b = 0; b < kBeams; ++b) {
    const double elevation = (2.0 - 26.8 * b / (kBeams - 1)) * M_PI / 180.0;
    for (int a = 0; a < kAzimuths; ++a) {
      const double azimuth = 2.0 * M_PI * a / kAzimuths;
      const Eigen::Vector3d local(std::cos(elevation) * std::cos(azimuth),
                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Eigen::Vector3d d = pose.linear() * local;
      double range = kMaxRange;
      if (d.z() < 0) {
        // Fixed-point iteration onto the undulating ground: contracts while its slope (< 0.015)
        // stays below the ray's.
        double t = -origin.z() / d.z();
        for (int k = 0; k < 6 && t < kMaxRange; ++k) {
          const Eigen::Vector3d p = origin + t * d;
          t = (groundHeight(p.x(), p.y()) - origin.z()) / d.z();
        }
        if (t > 0) range = std::min(range, t);
      }
      const Eigen::Vector3d inv = d.cwiseInverse();
      for (const Box& box : scene) {
        double t = range;
        if (hitBox(box, origin, inv, &t)) range = t;
      }
      if (range >= kMaxRange) continue;
      points.push_back(local * (range + noise(random)) + Eigen::Vector3d(0, 0, kHeight));
    }
  }
  return points;
}

// Ten frames along a gently curving street at 10 m/s. The street is there for timing: its
// accuracy is reported (final_error_m) but poor. With a perfectly regular 64 x 2000 scan
// pattern over near-flat ground, successive scans put their ground rings at the same
// sensor-relative places, and point-to-point ICP finds a lower cost at "not moving" than at the
// truth (both are minima; checked by registering from the true pose). The real KITTI scans,
// with real ground and clutter, do not show it; a synthetic accuracy test needs a rougher world.
Pose3 syntheticPose(int i) {
  Pose3 pose = Pose3::Identity();
  pose.translation() = Eigen::Vector3d(1.0 * i, 0.02 * i * i, 0);
  pose.linear() = Eigen::AngleAxisd(0.004 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

const std::vector<std::vector<Eigen::Vector3d>>& syntheticScans() {
  static const std::vector<std::vector<Eigen::Vector3d>> scans = [] {
    const std::vector<Box> scene = street();
    std::vector<std::vector<Eigen::Vector3d>> out;
    for (int i = 0; i < 10; ++i) out.push_back(castScan(scene, syntheticPose(i)));
    return out;
  }();
  return scans;
}

std::vector<std::vector<Eigen::Vector3d>> realScansDouble() {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const PointCloud& scan : realScans()) {
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3f& p : scan.points) points.push_back(p.cast<double>());
    out.push_back(std::move(points));
  }
  return out;
}

// A whole drive per iteration, from a fresh pipeline: the first frame only starts the map, so
// this slightly flatters the rate, by about (1 - 1/n) of one registration.
// `truth`, when given, is the pose of the last scan in the frame of the first: its error is
// reported as final_error_m (a sanity check that the rate is not bought with accuracy).
void runDrive(benchmark::State& state, const std::vector<std::vector<Eigen::Vector3d>>& scans,
              const Pose3* truth = nullptr) {
  odo::LidarOdometryConfig config;
  config.registration.max_threads = static_cast<int>(state.range(0));
  std::size_t points = 0, flagged = 0, iterations = 0, source = 0;
  Pose3 last = Pose3::Identity();
  for (auto _ : state) {
    odo::LidarOdometry odometry(config);
    for (std::size_t i = 0; i < scans.size(); ++i) {
      const odo::OdometryFrame frame = odometry.registerFrame(scans[i], {}, 0.1 * i);
      iterations += frame.iterations;
      source += frame.source_points;
      flagged += (frame.flags & (odo::kOdometryFailed | odo::kOdometryDegenerate)) != 0;
      benchmark::DoNotOptimize(frame.pose);
      last = frame.pose;
    }
  }
  for (const auto& scan : scans) points += scan.size();
  state.SetItemsProcessed(state.iterations() * scans.size());
  state.counters["points_per_scan"] = static_cast<double>(points) / scans.size();
  const double frames = static_cast<double>(state.iterations() * scans.size());
  state.counters["flagged"] = static_cast<double>(flagged) / state.iterations();
  state.counters["icp_iterations"] = iterations / frames;
  state.counters["source_points"] = source / frames;
  if (truth) state.counters["final_error_m"] = (last.translation() - truth->translation()).norm();
}

void BM_OdometryRealScans(benchmark::State& state) {
  static const auto scans = realScansDouble();
  runDrive(state, scans);
}
BENCHMARK(BM_OdometryRealScans)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_OdometrySynthetic(benchmark::State& state) {
  const Pose3 truth = syntheticPose(0).inverse() * syntheticPose(9);
  runDrive(state, syntheticScans(), &truth);
}
BENCHMARK(BM_OdometrySynthetic)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The part of a frame before ICP: float -> double, crop, azimuth times, deskew, two voxel passes.
void BM_Preprocess(benchmark::State& state) {
  const PointCloud& scan = realScans()[1];
  pidloc::Vector6d xi;
  xi << 0.7, 0, 0, 0, 0, 0.004;
  const Pose3 sweep = pidloc::expSE3(xi);
  for (auto _ : state) {
    std::vector<Eigen::Vector3d> points(scan.size());
    for (std::size_t i = 0; i < points.size(); ++i) points[i] = scan.points[i].cast<double>();
    odo::cropRange(&points, nullptr, 5.0, 100.0);
    odo::deskew(&points, odo::azimuthTimestamps(points), sweep);
    const auto map_points = odo::voxelDownsample(points, 0.5);
    benchmark::DoNotOptimize(odo::voxelDownsample(map_points, 1.5));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Preprocess)->Unit(benchmark::kMillisecond);

// --- Correspondence search: voxel hash (27 voxels) against a kd-tree. ------------------------
struct SearchProblem {
  std::vector<Eigen::Vector3d> map_points;  // scan 0, 0.5 m sampling, as the local map holds
  std::vector<Eigen::Vector3d> queries;     // scan 1, 1.5 m sampling, as ICP's source
};

const SearchProblem& searchProblem() {
  static const SearchProblem problem = [] {
    const auto scans = realScansDouble();
    SearchProblem p;
    std::vector<Eigen::Vector3d> a = scans[0], b = scans[1];
    odo::cropRange(&a, nullptr, 5.0, 100.0);
    odo::cropRange(&b, nullptr, 5.0, 100.0);
    odo::VoxelHashMap map(1.0, 100.0, 20);
    map.addPoints(odo::voxelDownsample(a, 0.5));
    p.map_points = map.pointCloud();
    p.queries = odo::voxelDownsample(odo::voxelDownsample(b, 0.5), 1.5);
    return p;
  }();
  return problem;
}

// One ICP iteration's worth of queries.
void BM_SearchVoxelHash(benchmark::State& state) {
  const SearchProblem& p = searchProblem();
  odo::VoxelHashMap map(1.0, 100.0, 20);
  map.addPoints(p.map_points);
  for (auto _ : state) {
    double total = 0.0;
    Eigen::Vector3d closest;
    double d2 = 0;
    for (const Eigen::Vector3d& q : p.queries) {
      if (map.nearest(q, &closest, &d2)) total += d2;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * p.queries.size());
  state.counters["map_points"] = static_cast<double>(p.map_points.size());
}
BENCHMARK(BM_SearchVoxelHash)->Unit(benchmark::kMicrosecond);

struct CloudAdaptor {
  const std::vector<Eigen::Vector3d>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                        CloudAdaptor, 3>;

void BM_SearchKdTreeQueries(benchmark::State& state) {
  const SearchProblem& p = searchProblem();
  CloudAdaptor cloud{p.map_points};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  for (auto _ : state) {
    double total = 0.0;
    for (const Eigen::Vector3d& q : p.queries) {
      std::size_t index = 0;
      double d2 = 0;
      nanoflann::KNNResultSet<double> result(1);
      result.init(&index, &d2);
      tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
      total += d2;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * p.queries.size());
}
BENCHMARK(BM_SearchKdTreeQueries)->Unit(benchmark::kMicrosecond);

// The map changes every frame, so a kd-tree pays this once per frame; the hash map's update is
// incremental (addPoints of one scan, measured next).
void BM_SearchKdTreeBuild(benchmark::State& state) {
  const SearchProblem& p = searchProblem();
  CloudAdaptor cloud{p.map_points};
  for (auto _ : state) {
    KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    benchmark::DoNotOptimize(tree.root_node);
  }
}
BENCHMARK(BM_SearchKdTreeBuild)->Unit(benchmark::kMicrosecond);

void BM_VoxelHashMapUpdate(benchmark::State& state) {
  const SearchProblem& p = searchProblem();
  for (auto _ : state) {
    state.PauseTiming();
    odo::VoxelHashMap map(1.0, 100.0, 20);
    map.addPoints(p.map_points);
    state.ResumeTiming();
    Pose3 pose = Pose3::Identity();
    pose.translation().x() = 0.7;
    map.update(p.map_points, pose);  // one frame's worth of new points
    benchmark::DoNotOptimize(map.numVoxels());
  }
}
BENCHMARK(BM_VoxelHashMapUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
