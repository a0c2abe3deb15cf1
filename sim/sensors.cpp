#include "pidloc/sim/sensors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pidloc/sim/random.h"

namespace pidloc::sim {
namespace {
constexpr float kShadowBias = 0.03f;

Eigen::Vector3f skyColour(const Eigen::Vector3f& direction) {
  const float up = std::clamp(direction.z(), 0.0f, 1.0f);
  return Eigen::Vector3f(0.75f, 0.82f, 0.92f) * (1.0f - up) +
         Eigen::Vector3f(0.35f, 0.5f, 0.8f) * up;
}

// Lambert with a sky ambient term and a hard sun shadow.
Eigen::Vector3f shade(const World& world, const RayHit& hit, const Eigen::Vector3f& albedo,
                      const Eigen::Vector3f& sun, bool shadows) {
  const float lambert = std::max(0.0f, hit.normal.dot(sun));
  float light = 0.0f;
  if (lambert > 0.0f) {
    const bool dark =
        shadows && world.scene().occluded(hit.point + kShadowBias * hit.normal, sun, 0.0f, 1000.0f);
    light = dark ? 0.0f : lambert;
  }
  const float ambient = 0.3f + 0.15f * std::max(0.0f, hit.normal.z());
  return albedo * (ambient + 0.8f * light);
}

unsigned char toByte(float linear, float noise) {
  const float srgb = std::pow(std::clamp(linear, 0.0f, 1.0f), 1.0f / 2.2f);
  return static_cast<unsigned char>(std::clamp(255.0f * srgb + noise + 0.5f, 0.0f, 255.0f));
}
}  // namespace

Eigen::Vector3f sunDirection(float azimuth, float elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
          std::sin(elevation)};
}

PointCloud scanLidar(const World& world, const Pose3& map_from_velodyne, const LidarConfig& config,
                     std::uint64_t noise_key, LidarTruth* truth, const Vector6d& sweep_motion) {
  const int beams = config.beams, steps = config.azimuth_steps;
  // The firing at column k happens at sweep fraction (k + phase) / steps.
  const double phase = config.random_phase ? uniformFromKey(hashKey(noise_key, 0x9a5eULL)) : 0.0;
  const bool moving = sweep_motion.norm() > 1e-12;
  std::vector<Pose3> column_pose(moving ? steps : 0);  // mid-sweep frame <- firing frame
  for (int k = 0; k < int(column_pose.size()); ++k)
    column_pose[k] = expSE3(((k + phase) / steps - 0.5) * sweep_motion);
  const std::size_t rays = std::size_t(beams) * steps;
  std::vector<float> ranges(rays, -1.0f), reflectance(rays, 0.0f), true_ranges(rays, 0.0f);
  std::vector<Material> materials(rays, Material::kNone);
  std::vector<Eigen::Vector3f> local(rays);
  const Eigen::Matrix3f rotation = map_from_velodyne.linear().cast<float>();
  const Eigen::Vector3f origin = map_from_velodyne.translation().cast<float>();

  tbb::parallel_for(tbb::blocked_range<int>(0, beams), [&](const tbb::blocked_range<int>& range) {
    Eigen::Vector3f origins[16], directions[16];
    RayHit hits[16];
    for (int b = range.begin(); b < range.end(); ++b) {
      const double elevation =
          (config.elevation_max_deg +
           (config.elevation_min_deg - config.elevation_max_deg) * b / std::max(1, beams - 1)) *
          M_PI / 180.0;
      for (int k0 = 0; k0 < steps; k0 += 16) {
        const int count = std::min(16, steps - k0);
        for (int j = 0; j < count; ++j) {
          // Azimuth 0 looks forward (+x); the scan turns counter-clockwise as the HDL-64E's does.
          const double azimuth = M_PI - 2.0 * M_PI * (k0 + j + phase) / steps;
          const Eigen::Vector3f d(float(std::cos(elevation) * std::cos(azimuth)),
                                  float(std::cos(elevation) * std::sin(azimuth)),
                                  float(std::sin(elevation)));
          local[std::size_t(b) * steps + k0 + j] = d;
          if (moving) {
            const Pose3& firing = column_pose[k0 + j];
            origins[j] = origin + rotation * firing.translation().cast<float>();
            directions[j] = rotation * (firing.linear().cast<float>() * d);
          } else {
            origins[j] = origin;
            directions[j] = rotation * d;
          }
        }
        world.scene().intersect16(origins, directions, count, float(config.min_range),
                                  float(config.max_range), hits);
        for (int j = 0; j < count; ++j) {
          if (!hits[j].hit) continue;
          const std::size_t index = std::size_t(b) * steps + k0 + j;
          const std::uint64_t key = hashKey(noise_key, index);
          const Surface surface = world.surfaceAt(hits[j]);
          const float incidence = std::abs(hits[j].normal.dot(directions[j]));
          // Dropouts: at random, at grazing incidence, and through glass half the time.
          if (uniformFromKey(key) < config.dropout || incidence < 0.06f) continue;
          if ((surface.material == Material::kWindow || surface.material == Material::kCarWindow) &&
              uniformFromKey(key + 7) < 0.5) {
            continue;
          }
          materials[index] = surface.material;
          true_ranges[index] = hits[j].distance;
          ranges[index] = hits[j].distance + float(config.range_noise * normalFromKey(key + 1));
          const float r = lidarReflectance(surface.material) * (0.55f + 0.45f * incidence) +
                          0.03f * float(normalFromKey(key + 2));
          reflectance[index] = std::clamp(r, 0.0f, 1.0f);
        }
      }
    }
  });

  PointCloud cloud;
  cloud.points.reserve(rays);
  cloud.reflectance.reserve(rays);
  if (truth) {
    truth->materials.clear();
    truth->true_ranges.clear();
  }
  for (std::size_t i = 0; i < rays; ++i) {
    if (ranges[i] <= 0.0f) continue;
    // The sensor reports range and direction in its own frame at the moment of firing, as an
    // HDL-64E does: a moving car's sweep is distorted, and undoing that is the odometry's job.
    cloud.points.push_back(ranges[i] * local[i]);
    cloud.reflectance.push_back(reflectance[i]);
    if (truth) {
      truth->materials.push_back(materials[i]);
      truth->true_ranges.push_back(true_ranges[i]);
    }
  }
  return cloud;
}

cv::Mat renderCamera(const World& world, const Pose3& map_from_camera, const Eigen::Matrix3d& K,
                     cv::Size size, const CameraConfig& config, std::uint64_t noise_key,
                     CameraTruth* truth) {
  cv::Mat image(size, CV_8UC3);
  if (truth) {
    truth->depth = cv::Mat(size, CV_32F, cv::Scalar(0));
    truth->material = cv::Mat(size, CV_8U, cv::Scalar(0));
  }
  const Eigen::Matrix3f rotation = map_from_camera.linear().cast<float>();
  const Eigen::Vector3f origin = map_from_camera.translation().cast<float>();
  const Eigen::Matrix3f k_inverse = K.inverse().cast<float>();
  const WorldStyle& style = world.style();
  const Eigen::Vector3f sun = sunDirection(style.ground_sun_azimuth, style.ground_sun_elevation);

  tbb::parallel_for(
      tbb::blocked_range<int>(0, size.height, 4), [&](const tbb::blocked_range<int>& range) {
        Eigen::Vector3f origins[16], directions[16], camera_rays[16];
        RayHit hits[16];
        for (int v = range.begin(); v < range.end(); ++v) {
          cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
          for (int u0 = 0; u0 < size.width; u0 += 16) {
            const int count = std::min(16, size.width - u0);
            for (int j = 0; j < count; ++j) {
              camera_rays[j] = k_inverse * Eigen::Vector3f(float(u0 + j), float(v), 1.0f);  // z = 1
              origins[j] = origin;
              directions[j] = (rotation * camera_rays[j]).normalized();
            }
            world.scene().intersect16(origins, directions, count, 0.05f, 2000.0f, hits);
            for (int j = 0; j < count; ++j) {
              Eigen::Vector3f colour;
              if (!hits[j].hit) {
                colour = skyColour(directions[j]);
              } else {
                const Surface surface = world.surfaceAt(hits[j]);
                colour = shade(world, hits[j], surface.albedo, sun, config.shadows);
                const float haze = 1.0f - std::exp(-hits[j].distance / 600.0f);
                colour =
                    colour * (1.0f - haze) +
                    skyColour(Eigen::Vector3f(directions[j].x(), directions[j].y(), 0.0f)) * haze;
                if (truth) {
                  // Ray length along a unit direction; the camera-frame z of that point.
                  truth->depth.at<float>(v, u0 + j) = hits[j].distance / camera_rays[j].norm();
                  truth->material.at<uchar>(v, u0 + j) = static_cast<uchar>(surface.material);
                }
              }
              const std::uint64_t key = hashKey(noise_key, std::uint64_t(v) * size.width + u0 + j);
              const float n = float(config.noise_sigma * normalFromKey(key));
              // OpenCV's BGR order.
              row[u0 + j] =
                  cv::Vec3b(toByte(colour.z(), n), toByte(colour.y(), n), toByte(colour.x(), n));
            }
          }
        }
      });
  return image;
}

cv::Mat renderSatellite(const World& world, const Eigen::Vector2d& top_left, int cols, int rows,
                        double metres_per_pixel, cv::Mat* material) {
  const WorldStyle& style = world.style();
  const Eigen::Vector3f sun = sunDirection(style.sat_sun_azimuth, style.sat_sun_elevation);
  // Misregistration: the picture shows the world rotated and shifted a little about its centre.
  const Eigen::Vector2d centre = top_left + 0.5 * metres_per_pixel * Eigen::Vector2d(cols, -rows);
  const double angle = style.sat_rotation_deg * M_PI / 180.0;
  const Eigen::Rotation2Dd rotation(angle);
  const Eigen::Vector2d shift =
      style.sat_shift_m * Eigen::Vector2d(std::cos(angle * 997.0), std::sin(angle * 997.0));
  cv::Mat linear(rows, cols, CV_32FC3);
  if (material) *material = cv::Mat(rows, cols, CV_8U, cv::Scalar(0));
  const float top = 3000.0f;
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& range) {
    Eigen::Vector3f origins[16], directions[16];
    RayHit hits[16];
    for (int r = range.begin(); r < range.end(); ++r) {
      cv::Vec3f* row = linear.ptr<cv::Vec3f>(r);
      for (int c0 = 0; c0 < cols; c0 += 16) {
        const int count = std::min(16, cols - c0);
        for (int j = 0; j < count; ++j) {
          const Eigen::Vector2d nominal =
              top_left + metres_per_pixel * Eigen::Vector2d(c0 + j + 0.5, -(r + 0.5));
          const Eigen::Vector2d seen = centre + rotation * (nominal - centre) + shift;
          origins[j] = Eigen::Vector3f(float(seen.x()), float(seen.y()), top);
          directions[j] = -Eigen::Vector3f::UnitZ();
        }
        world.scene().intersect16(origins, directions, count, 0.0f, 2.0f * top, hits);
        for (int j = 0; j < count; ++j) {
          Eigen::Vector3f colour(0.2f, 0.3f, 0.15f);
          if (hits[j].hit) {
            const Surface surface = world.surfaceAt(hits[j]);
            colour = shade(world, hits[j], surface.albedo, sun, true);
            if (material) material->at<uchar>(r, c0 + j) = static_cast<uchar>(surface.material);
          }
          colour = colour.cwiseProduct(style.sat_gain) + style.sat_bias;
          row[c0 + j] = cv::Vec3f(colour.z(), colour.y(), colour.x());
        }
      }
    }
  });
  cv::Mat image(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const cv::Vec3f v = linear.at<cv::Vec3f>(r, c);
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(toByte(v[0], 0), toByte(v[1], 0), toByte(v[2], 0));
    }
  cv::GaussianBlur(image, image, cv::Size(0, 0), style.sat_blur_px);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, style.sat_jpeg_quality});
  return cv::imdecode(jpeg, cv::IMREAD_COLOR);
}

}  // namespace pidloc::sim
