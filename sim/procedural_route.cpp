#include "pidloc/sim/procedural_route.h"

#include <cmath>
#include <random>

namespace pidloc::sim {

Trajectory proceduralRoute(std::size_t frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 104729 + 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Trajectory t;
  double x = 0, z = 0, heading = 0, speed = 0;  // in the camera's ground plane: x right, z forward
  double target_speed = 9.0, turn_rate = 0.0;
  int segment_left = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    if (segment_left-- <= 0) {
      const double r = u(rng);
      if (r < 0.55) {  // a straight street
        turn_rate = 0.0;
        target_speed = 7.0 + 6.0 * u(rng);
        segment_left = 60 + int(120 * u(rng));
      } else if (r < 0.9) {  // a 90 degree turn at a junction, taken slowly
        target_speed = 4.5;
        segment_left = 30;
        turn_rate = (u(rng) < 0.5 ? 1.0 : -1.0) * (M_PI / 2) / (segment_left * 0.1);
      } else {  // a stop
        target_speed = 0.0;
        turn_rate = 0.0;
        segment_left = 25;
      }
    }
    speed += std::clamp(target_speed - speed, -0.25, 0.2);  // m/s per frame: gentle braking
    heading += turn_rate * 0.1 * std::min(1.0, speed / 4.5);
    x += speed * 0.1 * std::sin(heading);
    z += speed * 0.1 * std::cos(heading);
    Pose3 pose = Pose3::Identity();
    // Heading turns about the camera's y axis (down): positive heading turns to the right.
    pose.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
    pose.translation() << x, 0.0, z;
    t.poses.push_back(pose);
    t.stamps.push_back(0.1 * double(i));
  }
  return t;
}

}  // namespace pidloc::sim
