#include "pidloc/io/kitti_sequences.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "pidloc/io/data_error.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/io/kitti_calibration.h"
#include "pidloc/io/oxts.h"
#include "pidloc/io/text.h"
#include "pidloc/io/timestamps.h"
#include "pidloc/io/trajectory.h"

namespace pidloc {
namespace fs = std::filesystem;
namespace {
// The first `max_frames` of `items` (all when 0).
template <typename T>
void keepFirst(std::vector<T>* items, std::size_t max_frames) {
  if (max_frames > 0 && items->size() > max_frames) items->resize(max_frames);
}

void requireCount(const fs::path& file, std::size_t found, std::size_t expected, const char* what) {
  if (found != expected) {
    throw DataError(file.string(), "", fmt::format("{} {} (one per scan)", expected, what),
                    std::to_string(found));
  }
}
// KITTI names frames by their index (0000000000.bin, ...): a gap in the numbers is a missing
// scan, named as such (a count mismatch would blame the timestamps instead).
void requireConsecutiveFrames(const std::vector<fs::path>& files, const fs::path& folder) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string stem = files[i].stem().string();
    if (stem.empty() || stem.find_first_not_of("0123456789") != std::string::npos) return;
    // A number too long for 64 bits is no frame's (std::stoull would throw out_of_range).
    unsigned long long number = 0;
    const auto parsed = std::from_chars(stem.data(), stem.data() + stem.size(), number);
    if (parsed.ec == std::errc() && number == i) continue;
    const std::string missing =
        fmt::format("{:0{}d}{}", i, stem.size(), files[i].extension().string());
    throw DataError(
        (folder / missing).string(), "",
        "a scan for every frame (frames are numbered from 0 without gaps)",
        fmt::format("no such file: the scans go from {} to {}",
                    i == 0 ? std::string("the start") : files[i - 1].filename().string(),
                    files[i].filename().string()));
  }
}

// The OXTS packets are the scans' only when their times agree: each within half a scan period
// (KITTI's own differ by 10-25 ms).
void requireOxtsTimesMatchScans(const fs::path& oxts_stamps_file,
                                const std::vector<double>& scan_times) {
  const std::vector<Timestamp> oxts = readTimestamps(oxts_stamps_file);
  if (oxts.size() < scan_times.size()) {
    throw DataError(oxts_stamps_file.string(), "",
                    fmt::format("{} timestamps (one per scan)", scan_times.size()),
                    std::to_string(oxts.size()));
  }
  constexpr double kTolerance = 0.05;  // s
  for (std::size_t i = 0; i < scan_times.size(); ++i) {
    const double difference = oxts[i].seconds() - scan_times[i];
    if (!(std::abs(difference) <= kTolerance)) {
      throw DataError(oxts_stamps_file.string(), lineName(i + 1),
                      fmt::format("the time of scan {} within {} s (velodyne_points/"
                                  "timestamps.txt line {})",
                                  i, kTolerance, i + 1),
                      fmt::format("{} ({:+.3f} s)", formatTimestamp(oxts[i]), difference));
    }
  }
}
}  // namespace

KittiRawDrive::KittiRawDrive(const fs::path& drive, std::size_t max_frames) {
  path_ = drive;
  const fs::path date = drive.parent_path();
  const CamToCamCalibration cam = readCamToCamCalibration(date / "calib_cam_to_cam.txt");
  const RigidCalibration velo_to_cam = readRigidCalibration(date / "calib_velo_to_cam.txt");
  const RigidCalibration imu_to_velo = readRigidCalibration(date / "calib_imu_to_velo.txt");

  camera_.K = cam.cameras[2].P_rect.leftCols<3>();
  camera_.velo_to_camera = velodyneToRectifiedCamera(cam, velo_to_cam, 2);
  camera0_from_lidar_ = velodyneToRectifiedCamera(cam, velo_to_cam, 0);
  camera_.image_size =
      cv::Size(int(cam.cameras[2].rectified_size.x()), int(cam.cameras[2].rectified_size.y()));

  scan_files_ = listFrames(drive / "velodyne_points" / "data", ".bin");
  requireConsecutiveFrames(scan_files_, drive / "velodyne_points" / "data");
  const fs::path stamps_file = drive / "velodyne_points" / "timestamps.txt";
  const std::vector<Timestamp> stamps = readTimestamps(stamps_file);
  if (stamps.size() > scan_files_.size()) {  // frames numbered without gaps: the last ones
    throw DataError(
        (drive / "velodyne_points" / "data" / fmt::format("{:010d}.bin", scan_files_.size()))
            .string(),
        "",
        fmt::format("a scan for each of the {} times in {}", stamps.size(), stamps_file.string()),
        fmt::format("no such file: the scans end at {}", scan_files_.back().filename().string()));
  }
  requireCount(stamps_file, stamps.size(), scan_files_.size(), "timestamps");
  for (const Timestamp& t : stamps) times_.push_back(t.seconds());
  keepFirst(&scan_files_, max_frames);
  keepFirst(&times_, max_frames);
  std::error_code exists;
  if (fs::exists(drive / "oxts" / "timestamps.txt", exists))
    requireOxtsTimesMatchScans(drive / "oxts" / "timestamps.txt", times_);

  std::vector<OxtsPacket> packets;
  const fs::path oxts_dir = drive / "oxts" / "data";
  std::error_code ec;
  if (fs::exists(drive / "oxts" / "dataformat.txt", ec))
    checkOxtsDataFormat(drive / "oxts" / "dataformat.txt");
  for (const fs::path& scan : scan_files_) {
    image_files_.push_back(drive / "image_02" / "data" / (scan.stem().string() + ".png"));
    packets.push_back(readOxtsPacket(oxts_dir / (scan.stem().string() + ".txt")));
  }
  const LocalEnuFrame enu({packets.front().lat, packets.front().lon, packets.front().alt});
  const Pose3 velo_to_imu = imu_to_velo.transform().inverse();
  std::vector<Pose3> poses;
  for (const OxtsPacket& packet : packets) poses.push_back(enu.poseOf(packet) * velo_to_imu);
  ground_truth_ = std::move(poses);
  oxts_ = std::move(packets);
  vehicle_from_lidar_ = velo_to_imu;
}

namespace {
// T_velo_imu of KITTI's raw drives, calib_imu_to_velo.txt of 2011_09_26 (calib_time
// 25-May-2012): an odometry sequence does not calibrate the IMU, and its drives are raw drives
// of the same car.
RigidCalibration kittiImuToVelodyne() {
  RigidCalibration c;
  c.R << 9.999976e-01, 7.553071e-04, -2.035826e-03, -7.854027e-04, 9.998898e-01, -1.482298e-02,
      2.024406e-03, 1.482454e-02, 9.998881e-01;
  c.T << -8.086759e-01, 3.195559e-01, -7.997231e-01;
  return c;
}
}  // namespace

KittiOdometrySequence::KittiOdometrySequence(const fs::path& sequence, std::size_t max_frames) {
  path_ = sequence;
  const OdometryCalibration calibration = readOdometryCalibration(sequence / "calib.txt");
  // The vehicle (IMU) frame, as for raw drives: from a calib_imu_to_velo.txt beside calib.txt
  // when the user put the drive's own there, else KITTI's.
  std::error_code exists;
  const fs::path imu_file = sequence / "calib_imu_to_velo.txt";
  vehicle_from_lidar_ =
      (fs::exists(imu_file, exists) ? readRigidCalibration(imu_file) : kittiImuToVelodyne())
          .transform()
          .inverse();
  Eigen::Vector3d offset;
  splitRectifiedProjection(calibration.P[2], &camera_.K, &offset);
  camera_.velo_to_camera = Eigen::Translation3d(offset) * calibration.velo_to_cam;
  camera0_from_lidar_ = calibration.velo_to_cam;

  scan_files_ = listFrames(sequence / "velodyne", ".bin");
  times_ = readTimes(sequence / "times.txt");
  requireCount(sequence / "times.txt", times_.size(), scan_files_.size(), "times");
  const std::size_t frames = scan_files_.size();
  keepFirst(&scan_files_, max_frames);
  keepFirst(&times_, max_frames);
  for (const fs::path& scan : scan_files_) {
    image_files_.push_back(sequence / "image_2" / (scan.stem().string() + ".png"));
  }
  std::error_code ec;
  if (fs::is_regular_file(image_files_.front(), ec)) {
    const cv::Mat first = cv::imread(image_files_.front().string(), cv::IMREAD_COLOR);
    if (!first.empty()) camera_.image_size = first.size();
  }

  const fs::path candidates[] = {
      sequence / "poses.txt",
      sequence.parent_path().parent_path() / "poses" / (sequence.filename().string() + ".txt")};
  for (const fs::path& file : candidates) {
    if (!fs::is_regular_file(file, ec)) continue;
    const Trajectory camera_poses = readTrajectory(file, TrajectoryFormat::kKitti);
    requireCount(file, camera_poses.size(), frames, "poses");
    const Pose3& tr = calibration.velo_to_cam;
    std::vector<Pose3> poses;
    for (const Pose3& p : camera_poses.poses) poses.push_back(tr.inverse() * p * tr);
    keepFirst(&poses, max_frames);
    ground_truth_ = std::move(poses);
    break;
  }
}

}  // namespace pidloc
