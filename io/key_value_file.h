#pragma once
// KITTI's calibration files are "key: values" a line (calib_cam_to_cam.txt, calib_velo_to_cam.txt,
// calib_imu_to_velo.txt, odometry calib.txt). This reads them once, remembers each key's line,
// and hands out typed values with errors that name the file, the key and its line.

#include <Eigen/Core>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace pidloc {

class KeyValueFile {
 public:
  // `source` is the name used in errors (the file's path).
  static KeyValueFile parse(std::string_view text, const std::string& source);

  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  // Exactly `count` finite numbers under `key`; a missing key or a wrong count is a DataError.
  std::vector<double> numbers(const std::string& key, std::size_t count) const;
  template <int Rows, int Cols>
  Eigen::Matrix<double, Rows, Cols> matrix(const std::string& key) const {
    const std::vector<double> v = numbers(key, Rows * Cols);
    Eigen::Matrix<double, Rows, Cols> m;
    for (int r = 0; r < Rows; ++r)
      for (int c = 0; c < Cols; ++c) m(r, c) = v[r * Cols + c];  // KITTI stores row-major
    return m;
  }
  const std::string& source() const { return source_; }

 private:
  struct Entry {
    std::size_t line = 0;
    std::string value;
  };
  std::string source_;
  std::map<std::string, Entry> entries_;
};

}  // namespace pidloc
