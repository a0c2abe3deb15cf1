#pragma once
// KITTI raw OXTS packets (oxts/data/NNNNNNNNNN.txt): 30 values a file, in the order of
// oxts/dataformat.txt. Angles in radians, yaw 0 = East, counter-clockwise positive.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

struct OxtsPacket {
  double lat = 0, lon = 0, alt = 0;           // deg, deg, m
  double roll = 0, pitch = 0, yaw = 0;        // rad
  double vn = 0, ve = 0;                      // m/s towards north / east
  double vf = 0, vl = 0, vu = 0;              // m/s forward / left / up (vehicle frame)
  double ax = 0, ay = 0, az = 0;              // m/s^2, IMU x / y / z
  double af = 0, al = 0, au = 0;              // m/s^2 forward / left / up
  double wx = 0, wy = 0, wz = 0;              // rad/s about IMU x / y / z
  double wf = 0, wl = 0, wu = 0;              // rad/s about forward / left / up
  double pos_accuracy = 0, vel_accuracy = 0;  // m, m/s
  int navstat = 0, numsats = 0, posmode = 0, velmode = 0, orimode = 0;
};

// The packet's twist (vf, vl, vu, wf, wl, wu): velocity (m/s) and angular rate (rad/s) in the
// vehicle frame, as the INS measures them.
inline Eigen::Matrix<double, 6, 1> twistOf(const OxtsPacket& p) {
  return (Eigen::Matrix<double, 6, 1>() << p.vf, p.vl, p.vu, p.wf, p.wl, p.wu).finished();
}
// The accelerometers' specific force (ax, ay, az), vehicle frame, m/s^2.
inline Eigen::Vector3d specificForceOf(const OxtsPacket& p) {
  return {p.ax, p.ay, p.az};
}

constexpr int kOxtsFieldCount = 30;

// The field names of dataformat.txt, in file order (KITTI's own file names the z acceleration
// "ay" twice; here it is "az").
const std::vector<std::string>& oxtsFieldNames();

OxtsPacket parseOxtsPacket(std::string_view text, const std::string& source);
OxtsPacket readOxtsPacket(const std::filesystem::path& path);
std::string formatOxtsPacket(const OxtsPacket& packet);  // one line, round-trip exact
void writeOxtsPacket(const std::filesystem::path& path, const OxtsPacket& packet);

// dataformat.txt: checks that a drive's file lists the 30 fields in the expected order.
void checkOxtsDataFormat(const std::filesystem::path& path);
void writeOxtsDataFormat(const std::filesystem::path& path);

}  // namespace pidloc
