#include "pidloc/eval/trajectory_report.h"

#include <fmt/format.h>

#include <optional>

namespace pidloc::eval {
namespace {
using nlohmann::json;

json optionalNumber(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

std::optional<double> rpeTranslationRmse(const TrajectoryEvaluation& e) {
  if (e.rpe.empty()) return std::nullopt;
  return e.rpe.translation_m.rmse;
}
std::optional<double> rpeRotationRmse(const TrajectoryEvaluation& e) {
  if (e.rpe.empty()) return std::nullopt;
  return e.rpe.rotation_deg.rmse;
}

std::string formatted(const std::optional<double>& value, const char* missing, int decimals) {
  return value ? fmt::format("{:.{}f}", *value, decimals) : std::string(missing);
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// A '|' inside a Markdown cell would split it.
std::string markdownCell(const std::string& text) {
  std::string escaped;
  for (char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
  return escaped;
}
}  // namespace

json evaluationToJson(const TrajectoryEvaluation& e) {
  json out;
  out["poses"] = e.poses;
  out["alignment"] = std::string(alignmentName(e.alignment));
  out["alignment_scale"] = e.ape.alignment.scale;
  out["associated_by_timestamp"] = e.associated_by_timestamp;
  out["unmatched_estimate_poses"] = e.unmatched_estimate_poses;
  out["ground_truth_coverage"] = e.ground_truth_coverage;
  const ErrorStatistics& ape = e.ape.translation_m;
  out["ape_trans_m"] = {
      {"rmse", ape.rmse}, {"mean", ape.mean}, {"median", ape.median}, {"max", ape.max}};
  out["rpe_delta"] = e.rpe_delta;
  if (e.rpe.empty()) {
    out["rpe_trans_m"] = {{"rmse", nullptr}, {"mean", nullptr}};
    out["rpe_rot_deg"] = {{"rmse", nullptr}, {"mean", nullptr}};
  } else {
    out["rpe_trans_m"] = {{"rmse", e.rpe.translation_m.rmse}, {"mean", e.rpe.translation_m.mean}};
    out["rpe_rot_deg"] = {{"rmse", e.rpe.rotation_deg.rmse}, {"mean", e.rpe.rotation_deg.mean}};
  }
  out["kitti_t_err_pct"] = optionalNumber(e.kitti.translation_error_pct);
  out["kitti_r_err_deg_per_100m"] = optionalNumber(e.kitti.rotation_error_deg_per_100m);
  out["kitti_segments"] = e.kitti.segments.size();
  out["warnings"] = e.warnings;
  return out;
}

std::string evaluationSummary(const TrajectoryEvaluation& e) {
  const ErrorStatistics& ape = e.ape.translation_m;
  std::string text = fmt::format(
      "{} poses, align {}{}: APE rmse {:.4f} m (mean {:.4f}, median {:.4f}, max {:.4f})", e.poses,
      alignmentName(e.alignment),
      e.alignment == Alignment::kSim3 ? fmt::format(" (scale {:.5f})", e.ape.alignment.scale) : "",
      ape.rmse, ape.mean, ape.median, ape.max);
  text +=
      fmt::format("; RPE({}) {} m, {} deg", e.rpe_delta, formatted(rpeTranslationRmse(e), "n/a", 4),
                  formatted(rpeRotationRmse(e), "n/a", 4));
  text += fmt::format("; KITTI t_err {} %, r_err {} deg/100m",
                      formatted(e.kitti.translation_error_pct, "n/a", 3),
                      formatted(e.kitti.rotation_error_deg_per_100m, "n/a", 3));
  return text;
}

std::string markdownTable(const std::vector<NamedEvaluation>& rows) {
  std::string table =
      "| name | poses | APE RMSE (m) | RPE trans RMSE (m) | RPE rot RMSE (deg) | t_err (%) | "
      "r_err (deg/100 m) |\n"
      "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const NamedEvaluation& row : rows) {
    const TrajectoryEvaluation& e = row.evaluation;
    table += fmt::format(
        "| {} | {} | {:.4f} | {} | {} | {} | {} |\n", markdownCell(row.name), e.poses,
        e.ape.translation_m.rmse, formatted(rpeTranslationRmse(e), "n/a", 4),
        formatted(rpeRotationRmse(e), "n/a", 4), formatted(e.kitti.translation_error_pct, "n/a", 3),
        formatted(e.kitti.rotation_error_deg_per_100m, "n/a", 3));
  }
  return table;
}

std::string csvTable(const std::vector<NamedEvaluation>& rows) {
  // Full precision: the CSV is for scripts, the Markdown for people.
  std::string table =
      "name,poses,ape_rmse,rpe_trans_rmse,rpe_rot_rmse,t_err_pct,r_err_deg_per_100m\n";
  auto number = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.9g}", *v) : std::string();
  };
  for (const NamedEvaluation& row : rows) {
    const TrajectoryEvaluation& e = row.evaluation;
    table += fmt::format("{},{},{},{},{},{},{}\n", csvField(row.name), e.poses,
                         number(e.ape.translation_m.rmse), number(rpeTranslationRmse(e)),
                         number(rpeRotationRmse(e)), number(e.kitti.translation_error_pct),
                         number(e.kitti.rotation_error_deg_per_100m));
  }
  return table;
}

}  // namespace pidloc::eval
