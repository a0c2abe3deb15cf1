#include "pidloc/frontend/pidloc/pidloc_config.h"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "pidloc/io/config_reader.h"
#include "pidloc/io/data_error.h"

namespace pidloc {
namespace {

std::vector<int> readInts(ConfigSection& s, const std::string& key,
                          const std::vector<int>& fallback, std::size_t size, double min,
                          double max) {
  std::vector<double> d(fallback.begin(), fallback.end());
  if (d.size() != size) d.assign(size, d.empty() ? min : d.back());
  std::vector<double> v = s.numbers(key, d, size, min, max);
  std::vector<int> out;
  for (double x : v) out.push_back(int(std::lround(x)));
  return out;
}

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += fmt::format("{},", x);
  return s;
}
std::string join(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += fmt::format("{:.6g},", x);
  return s;
}

// FNV-1a: stable across platforms and runs, unlike std::hash.
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

std::string PidlocConfig::describeArchitecture() const {
  const PidlocDataConfig& d = data;
  const PidlocNetworkConfig& n = network;
  return fmt::format(
             "ground={}x{} sat={} tile={}@{:.6g} points={} order={} shift={:.6g},{:.6g},{:.6g} | "
             "encoder={} widths={} convs={} dims={} norm={} branches={} head={} pe={} iters={} "
             "scale={} detach={} frame={} hc={} phi={} pe_dims={} psi={} i={:.6g},{},{},{},{} d={}",
             d.ground_width, d.ground_height, d.satellite_size, d.tile_size,
             d.tile_metres_per_pixel, d.num_points, d.point_order, d.shift_x_m, d.shift_y_m,
             d.shift_yaw_deg, n.encoder, join(n.encoder_widths), join(n.encoder_convs),
             join(n.feature_dims), n.normalize_features, n.branches, n.pose_head,
             n.positional_encoding, n.iterations, join(n.level_scale), n.detach_between_levels,
             n.update_frame, n.head_channels, join(n.point_mlp), join(n.pe_dims), join(n.psi_dims),
             n.i_radius_fraction, n.i_samples_per_side, n.i_layout, n.i_yaw, n.i_scale_with_level,
             n.d_mode) +
         // Appended only when present, so checkpoints made before the head keep their fingerprint.
         (n.covariance_head == "none" ? std::string() : " cov=" + n.covariance_head);
}

std::string PidlocConfig::fingerprint() const {
  return fmt::format("{:016x}", fnv1a(describeArchitecture()));
}

PidlocConfig parsePidlocConfig(const std::string& text, const std::string& source) {
  PidlocConfig c;
  c.source_text = text;
  ConfigFile file = ConfigFile::parse(text, source);
  ConfigSection root = file.root();

  ConfigSection data = root.section("data");
  PidlocDataConfig& d = c.data;
  d.root = data.text("root", d.root);
  d.train_split = data.text("train_split", d.train_split);
  d.ground_width = int(data.integer("ground_width", d.ground_width, 16, 4096));
  d.ground_height = int(data.integer("ground_height", d.ground_height, 8, 4096));
  d.satellite_size = int(data.integer("satellite_size", d.satellite_size, 16, 4096));
  d.tile_size = int(data.integer("tile_size", d.tile_size, 16, 8192));
  d.tile_metres_per_pixel =
      data.number("tile_metres_per_pixel", d.tile_metres_per_pixel, 0.01, 10.0);
  d.num_points = int(data.integer("num_points", d.num_points, 4, 100000));
  d.min_points = int(data.integer("min_points", d.min_points, 1, 100000));
  d.min_depth = data.number("min_depth", d.min_depth, 0.1, 100.0);
  d.max_depth = data.number("max_depth", d.max_depth, 1.0, 1000.0);
  d.point_order = data.text("point_order", d.point_order, {"azimuth", "random"});
  d.point_sampling = data.text("point_sampling", d.point_sampling, {"uniform", "range"});
  d.shift_x_m = data.number("shift_x_m", d.shift_x_m, 0.1, 500.0);
  d.shift_y_m = data.number("shift_y_m", d.shift_y_m, 0.1, 500.0);
  d.shift_yaw_deg = data.number("shift_yaw_deg", d.shift_yaw_deg, 0.1, 180.0);
  d.tiles = data.text("tiles", d.tiles, {"around-start", "ground-truth"});

  ConfigSection net = root.section("network");
  PidlocNetworkConfig& n = c.network;
  n.encoder = net.text("encoder", n.encoder, {"custom", "vgg16"});
  if (n.encoder == "vgg16") {
    n.encoder_widths = {64, 128, 256, 512, 512};
    n.encoder_convs = {2, 2, 3, 3, 3};
  }
  const int depth = int(net.integer("encoder_depth", int(n.encoder_widths.size()), 3, 8));
  if (n.encoder == "vgg16" && depth != 5) {
    throw DataError(source, "key 'network.encoder_depth'", "5 for the vgg16 encoder");
  }
  if (n.encoder == "custom") {
    n.encoder_widths =
        readInts(net, "encoder_widths", n.encoder_widths, std::size_t(depth), 1, 2048);
    n.encoder_convs = readInts(net, "encoder_convs", n.encoder_convs, std::size_t(depth), 1, 8);
  }
  n.feature_dims = readInts(net, "feature_dims", n.feature_dims, 3, 1, 1024);
  n.pretrained = net.text("pretrained", n.pretrained);
  n.normalize_features = net.flag("normalize_features", n.normalize_features);
  n.branches = net.text("branches", n.branches, {"P", "PI", "PD", "PID"});
  n.pose_head = net.text("pose_head", n.pose_head, {"spe", "avgpool", "maxpool", "weighted"});
  n.positional_encoding = net.flag("positional_encoding", n.positional_encoding);
  n.iterations = int(net.integer("iterations", n.iterations, 1, 50));
  n.level_scale = net.numbers("level_scale", n.level_scale, 3, 1e-3, 10.0);
  n.detach_between_levels = net.flag("detach_between_levels", n.detach_between_levels);
  n.update_frame = net.text("update_frame", n.update_frame, {"vehicle", "map"});
  n.head_channels = int(net.integer("head_channels", n.head_channels, 1, 4096));
  n.point_mlp = readInts(net, "point_mlp", n.point_mlp, 3, 1, 100000);
  n.pe_dims = readInts(net, "pe_dims", n.pe_dims, 3, 1, 4096);
  n.psi_dims = readInts(net, "psi_dims", n.psi_dims, 2, 1, 100000);
  n.i_radius_fraction = net.number("i_radius_fraction", n.i_radius_fraction, 0.01, 2.0);
  n.i_samples_per_side = int(net.integer("i_samples_per_side", n.i_samples_per_side, 1, 8));
  n.i_layout = net.text("i_layout", n.i_layout, {"axes", "grid"});
  n.i_yaw = net.flag("i_yaw", n.i_yaw);
  n.i_scale_with_level = net.flag("i_scale_with_level", n.i_scale_with_level);
  n.d_mode = net.text("d_mode", n.d_mode, {"norm", "signed"});
  n.covariance_head = net.text("covariance_head", n.covariance_head, {"none", "diagonal"});

  ConfigSection train = root.section("train");
  PidlocTrainConfig& t = c.train;
  t.epochs = int(train.integer("epochs", t.epochs, 1, 100000));
  t.batch_size = int(train.integer("batch_size", t.batch_size, 1, 4096));
  t.learning_rate = train.number("learning_rate", t.learning_rate, 1e-8, 1.0);
  t.grad_clip = train.number("grad_clip", t.grad_clip, 0.0, 1e6);
  t.yaw_loss_weight = train.number("yaw_loss_weight", t.yaw_loss_weight, 0.0, 1e3);
  t.nll_weight = train.number("nll_weight", t.nll_weight, 0.0, 1e3);
  t.seed = std::uint64_t(train.integer("seed", (long long)t.seed, 0, (1LL << 62)));
  t.device = train.text("device", t.device);
  t.threads = int(train.integer("threads", t.threads, 1, 1024));
  t.out = train.text("out", t.out);
  t.checkpoint_every = int(train.integer("checkpoint_every", t.checkpoint_every, 1, 10000000));
  t.max_minutes = train.number("max_minutes", t.max_minutes, 0.0, 1e6);
  t.log_every = int(train.integer("log_every", t.log_every, 1, 1000000));
  t.cache_frames = train.flag("cache_frames", t.cache_frames);
  t.colour_jitter = train.number("colour_jitter", t.colour_jitter, 0.0, 1.0);
  t.init_from = train.text("init_from", t.init_from);
  t.rank_timeout_s = train.number("rank_timeout_s", t.rank_timeout_s, 1.0, 86400.0);
  file.finish();

  if (d.min_points > d.num_points) {
    throw DataError(source, "key 'data.min_points'",
                    fmt::format("at most data.num_points ({})", d.num_points),
                    std::to_string(d.min_points));
  }
  if (d.min_depth >= d.max_depth) {
    throw DataError(source, "key 'data.min_depth'", "a value below data.max_depth");
  }
  if (t.device != "cpu" && t.device.rfind("cuda", 0) != 0) {
    throw DataError(source, "key 'train.device'", "cpu, cuda or cuda:N", t.device);
  }
  return c;
}

PidlocConfig loadPidlocConfig(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw DataError(path.string(), "", "a readable PIDLoc configuration (YAML)", "no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parsePidlocConfig(ss.str(), path.string());
}

}  // namespace pidloc
