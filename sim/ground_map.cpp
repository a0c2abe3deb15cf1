#include "pidloc/sim/ground_map.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "pidloc/sim/random.h"

namespace pidloc::sim {
namespace {
Eigen::Vector3f modulate(const Eigen::Vector3f& colour, float factor) {
  return (colour * factor).cwiseMax(0.0f).cwiseMin(1.0f);
}
}  // namespace

GroundMap::GroundMap(const DrivePath& path, const WorldStyle& style, std::uint64_t layout_seed,
                     const GroundMapConfig& config)
    : style_(style), config_(config) {
  if (path.size() == 0) throw std::invalid_argument("GroundMap: empty drive");
  // The road centreline runs half a lane to the vehicle's left: it drives in the right lane.
  std::vector<Eigen::Vector2d> centreline;
  for (const Pose3& pose : path.imu_poses) {
    const Eigen::Vector3d left = pose.linear().col(1);
    Eigen::Vector2d l(left.x(), left.y());
    l = l.norm() > 1e-6 ? l.normalized() : Eigen::Vector2d(0, 1);
    centreline.push_back(pose.translation().head<2>() + 0.5 * style.lane_width * l);
  }
  min_corner_ = max_corner_ = centreline.front();
  for (const auto& p : centreline) {
    min_corner_ = min_corner_.cwiseMin(p);
    max_corner_ = max_corner_.cwiseMax(p);
  }
  min_corner_ -= Eigen::Vector2d::Constant(config.margin);
  max_corner_ += Eigen::Vector2d::Constant(config.margin);
  const double res = config.resolution;
  const int cols = static_cast<int>(std::ceil((max_corner_.x() - min_corner_.x()) / res));
  const int rows = static_cast<int>(std::ceil((max_corner_.y() - min_corner_.y()) / res));
  max_corner_ = min_corner_ + Eigen::Vector2d(cols * res, rows * res);
  auto toPixel = [&](const Eigen::Vector2d& p) {
    return cv::Point2d((p.x() - min_corner_.x()) / res, (max_corner_.y() - p.y()) / res);
  };

  // The road goes on beyond both ends of the drive, straight along its first and last heading.
  const double extension = config.margin;
  if (centreline.size() >= 2) {
    const Eigen::Vector2d first_dir = (centreline[1] - centreline[0]).normalized();
    const Eigen::Vector2d last_dir =
        (centreline.back() - centreline[centreline.size() - 2]).normalized();
    if (first_dir.allFinite() && last_dir.allFinite()) {
      std::vector<Eigen::Vector2d> extended;
      for (double s = extension; s > 0.0; s -= 1.0)
        extended.push_back(centreline.front() - s * first_dir);
      extended.insert(extended.end(), centreline.begin(), centreline.end());
      for (double s = 1.0; s <= extension; s += 1.0)
        extended.push_back(centreline.back() + s * last_dir);
      centreline = std::move(extended);
    }
  }
  std::vector<double> arc_at(centreline.size(), 0.0);
  for (std::size_t i = 1; i < centreline.size(); ++i)
    arc_at[i] = arc_at[i - 1] + (centreline[i] - centreline[i - 1]).norm();

  // Centreline pixels remember their segment; the distance transform finds each pixel's nearest
  // centreline pixel, and the exact distance is then taken to the segments around it (OpenCV's
  // labelled transform is a 5x5-mask approximation, which would make markings zig-zag).
  cv::Mat line(rows, cols, CV_8U, cv::Scalar(255));
  cv::Mat segment_of(rows, cols, CV_32S, cv::Scalar(-1));
  for (std::size_t i = 0; i + 1 < centreline.size(); ++i) {
    const Eigen::Vector2d a = centreline[i], b = centreline[i + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * res))));
    for (int k = 0; k <= steps; ++k) {
      const cv::Point2d px = toPixel(a + (double(k) / steps) * (b - a));
      const int c = int(px.x), r = int(px.y);
      if (c < 0 || r < 0 || c >= cols || r >= rows) continue;
      line.at<uchar>(r, c) = 0;
      segment_of.at<int>(r, c) = int(i);
    }
  }
  cv::Mat labels, approximate;
  cv::distanceTransform(line, approximate, labels, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  std::vector<int> segment_of_label;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (line.at<uchar>(r, c) == 0) {
        const int label = labels.at<int>(r, c);
        if (label >= int(segment_of_label.size())) segment_of_label.resize(label + 1, 0);
        segment_of_label[label] = segment_of.at<int>(r, c);
      }
  distance_.create(rows, cols, CV_32F);
  arc_.create(rows, cols, CV_32F);
  cv::Mat& arc = arc_;
  const int last_segment = int(centreline.size()) - 2;
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      for (int c = 0; c < cols; ++c) {
        const float approx = approximate.at<float>(r, c) * float(res);
        if (approx > 40.0f || last_segment < 0) {
          distance_.at<float>(r, c) = approx;
          arc.at<float>(r, c) = 0.0f;
          continue;
        }
        const Eigen::Vector2d p(min_corner_.x() + (c + 0.5) * res,
                                max_corner_.y() - (r + 0.5) * res);
        const int label = labels.at<int>(r, c);
        const int centre = label < int(segment_of_label.size()) ? segment_of_label[label] : 0;
        double best = 1e18, best_arc = 0.0;
        for (int i = std::max(0, centre - 3); i <= std::min(last_segment, centre + 3); ++i) {
          const Eigen::Vector2d a = centreline[i], ab = centreline[i + 1] - a;
          const double t =
              std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
          const double d = (a + t * ab - p).norm();
          if (d < best) {
            best = d;
            best_arc = arc_at[i] + t * ab.norm();
          }
        }
        distance_.at<float>(r, c) = float(std::min<double>(best, approx + 0.5));
        arc.at<float>(r, c) = float(best_arc);
      }
    }
  });

  noise_seed_ = hashKey(layout_seed, 0x67726f756e64ULL);

  // Terrain: each grid vertex takes the ground height of the nearest drive frame, then a blur
  // smooths the seams between distant parts of the drive.
  const double cell = config.height_cell;
  const int hc = static_cast<int>(std::ceil((max_corner_.x() - min_corner_.x()) / cell)) + 1;
  const int hr = static_cast<int>(std::ceil((max_corner_.y() - min_corner_.y()) / cell)) + 1;
  cv::Mat seeds(hr, hc, CV_8U, cv::Scalar(255));
  cv::Mat seed_height(hr, hc, CV_32F, cv::Scalar(0));
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector2d p = path.imu_poses[i].translation().head<2>();
    const int c = int(std::lround((p.x() - min_corner_.x()) / cell)),
              r = int(std::lround((max_corner_.y() - p.y()) / cell));
    if (c < 0 || r < 0 || c >= hc || r >= hr) continue;
    seeds.at<uchar>(r, c) = 0;
    seed_height.at<float>(r, c) = float(path.groundHeight(i));
  }
  cv::Mat seed_distance, seed_labels;
  cv::distanceTransform(seeds, seed_distance, seed_labels, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  std::vector<float> height_of_label(hc * std::size_t(hr) + 1, 0.0f);
  for (int r = 0; r < hr; ++r)
    for (int c = 0; c < hc; ++c)
      if (seeds.at<uchar>(r, c) == 0)
        height_of_label[seed_labels.at<int>(r, c)] = seed_height.at<float>(r, c);
  height_.create(hr, hc, CV_32F);
  for (int r = 0; r < hr; ++r)
    for (int c = 0; c < hc; ++c)
      height_.at<float>(r, c) = height_of_label[seed_labels.at<int>(r, c)];
  cv::GaussianBlur(height_, height_, cv::Size(0, 0), 3.0 / cell * 2.0, 0, cv::BORDER_REPLICATE);
}

bool GroundMap::sample(const cv::Mat& raster, const Eigen::Vector2f& p, float* value) const {
  // Pixel centres sit at (c + 0.5, r + 0.5) * resolution from the top-left corner.
  const double u = (p.x() - min_corner_.x()) / config_.resolution - 0.5;
  const double v = (max_corner_.y() - p.y()) / config_.resolution - 0.5;
  const int c = static_cast<int>(std::floor(u)), r = static_cast<int>(std::floor(v));
  if (c < 0 || r < 0 || c + 1 >= raster.cols || r + 1 >= raster.rows) return false;
  const float fu = float(u - c), fv = float(v - r);
  const float* top = raster.ptr<float>(r);
  const float* bottom = raster.ptr<float>(r + 1);
  *value = (top[c] * (1 - fu) + top[c + 1] * fu) * (1 - fv) +
           (bottom[c] * (1 - fu) + bottom[c + 1] * fu) * fv;
  return true;
}

void GroundMap::surfaceAt(const Eigen::Vector2f& p, Material* material,
                          Eigen::Vector3f* albedo) const {
  const WorldStyle& style = style_;
  float d = 1e6f;
  sample(distance_, p, &d);
  const float x = p.x(), y = p.y();
  const float lane = style.lane_width, road = roadEdge(), kerb = kerbEdge(), walk = sidewalkEdge();
  Material m;
  Eigen::Vector3f colour;
  if (d < road) {
    float s = 0.0f;
    sample(arc_, p, &s);
    // Near a junction of two road parts the arc length jumps; no dash is drawn across the jump.
    const bool centre_dash =
        d < 0.07f && std::fmod(s, style.dash_length + style.dash_gap) < style.dash_length;
    const bool edge_line = std::abs(d - (lane + 0.1f)) < 0.07f && style.parking_width > 0.5f;
    const bool kerb_line = std::abs(d - (road - 0.3f)) < 0.07f;
    m = centre_dash || edge_line || kerb_line ? Material::kLaneMarking : Material::kAsphalt;
    colour = m == Material::kLaneMarking ? style.marking : style.asphalt;
  } else if (d < kerb) {
    m = Material::kKerb;
    colour = style.kerb;
  } else if (d < walk) {
    m = Material::kSidewalk;
    const bool joint = std::fmod(std::abs(x), 0.4f) < 0.03f || std::fmod(std::abs(y), 0.4f) < 0.03f;
    colour = modulate(style.sidewalk, joint ? 0.75f : 1.0f);
  } else {
    const float land = fractalNoise(x / 25.0f, y / 25.0f, noise_seed_ + 11);
    if (land < 0.55f) {
      m = Material::kGrass;
      colour = style.grass;
    } else if (land < 0.66f) {
      m = Material::kSoil;
      colour = style.soil;
    } else {
      m = Material::kField;
      const bool furrow = std::fmod(std::abs(x + 0.3f * y), 1.2f) < 0.4f;
      colour = modulate(style.field, furrow ? 0.8f : 1.05f);
    }
  }
  *material = m;
  if (albedo) {
    const float grain = fractalNoise(x * 0.7f, y * 0.7f, noise_seed_);
    *albedo = modulate(colour, 1.0f + 2.0f * style.texture_contrast * (grain - 0.5f));
  }
}

Material GroundMap::materialAt(const Eigen::Vector2f& p) const {
  Material m;
  surfaceAt(p, &m, nullptr);
  return m;
}

float GroundMap::roadDistance(const Eigen::Vector2f& p) const {
  float d = 1e6f;
  return sample(distance_, p, &d) ? d : 1e6f;
}

float GroundMap::heightAt(const Eigen::Vector2f& p) const {
  const double u = (p.x() - min_corner_.x()) / config_.height_cell,
               v = (max_corner_.y() - p.y()) / config_.height_cell;
  const int c = std::clamp(static_cast<int>(std::floor(u)), 0, height_.cols - 2);
  const int r = std::clamp(static_cast<int>(std::floor(v)), 0, height_.rows - 2);
  const float fu = float(std::clamp(u - c, 0.0, 1.0)), fv = float(std::clamp(v - r, 0.0, 1.0));
  const float top = height_.at<float>(r, c) * (1 - fu) + height_.at<float>(r, c + 1) * fu;
  const float bottom =
      height_.at<float>(r + 1, c) * (1 - fu) + height_.at<float>(r + 1, c + 1) * fu;
  return top * (1 - fv) + bottom * fv;
}

void GroundMap::addTerrain(MeshBuilder* mesh) const {
  SceneObject terrain;
  terrain.material = Material::kGrass;
  terrain.terrain = true;
  const std::uint32_t id = mesh->addObject(terrain);
  const double cell = config_.height_cell;
  auto vertex = [&](int r, int c) {
    return Eigen::Vector3f(float(min_corner_.x() + c * cell), float(max_corner_.y() - r * cell),
                           height_.at<float>(r, c));
  };
  for (int r = 0; r + 1 < height_.rows; ++r)
    for (int c = 0; c + 1 < height_.cols; ++c)
      mesh->addQuad(vertex(r + 1, c), vertex(r + 1, c + 1), vertex(r, c + 1), vertex(r, c), id);
}

}  // namespace pidloc::sim
