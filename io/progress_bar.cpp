#include "pidloc/io/progress_bar.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace pidloc {
namespace {
std::string clock(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const long s = static_cast<long>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60)
                   : fmt::format("{}:{:02d}", s / 60, s % 60);
}
}  // namespace

ProgressBar::ProgressBar(std::string label, std::size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      interactive_(::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && done_ > 0) finish();
}

double ProgressBar::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::advance(std::size_t steps) {
  done_ = std::min(total_, done_ + steps);
  draw(false);
}

void ProgressBar::resumeAt(std::size_t done) {
  done_ = resumed_at_ = std::min(total_, done);
  draw(false);
}

void ProgressBar::setStatus(std::string status) {
  status_ = std::move(status);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
  if (interactive_) std::fputc('\n', stderr);
}

std::string ProgressBar::format(const std::string& label, std::size_t done, std::size_t total,
                                const std::string& unit, double elapsed_s,
                                const std::string& status, int width, std::size_t resumed_at) {
  const double fraction = total ? double(done) / double(total) : 1.0;
  const int filled = static_cast<int>(fraction * width);
  std::string bar(filled, '=');
  if (filled < width) bar += '>' + std::string(width - filled - 1, ' ');
  const std::size_t counted = done > resumed_at ? done - resumed_at : 0;
  const double rate = elapsed_s > 0 ? double(counted) / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : -1.0;
  std::string line = fmt::format("{} {:>{}}/{} [{}] {:.1f} {}/s elapsed {} ETA {}", label, done,
                                 std::to_string(total).size(), total, bar, rate, unit,
                                 clock(elapsed_s), clock(eta));
  if (!status.empty()) line += "  " + status;
  return line;
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const int decile = total_ ? static_cast<int>(10 * done_ / total_) : 10;
  if (interactive_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
    std::fprintf(
        stderr, "\r%s\033[K",
        format(label_, done_, total_, unit_, elapsedSeconds(), status_, 30, resumed_at_).c_str());
  } else {
    const bool minute = now - last_draw_ >= std::chrono::seconds(60);
    if (!force && decile == last_decile_ && !minute) return;
    if (done_ == last_drawn_) return;
    std::fprintf(
        stderr, "%s\n",
        format(label_, done_, total_, unit_, elapsedSeconds(), status_, 30, resumed_at_).c_str());
  }
  std::fflush(stderr);
  last_draw_ = now;
  last_decile_ = decile;
  last_drawn_ = done_;
}

}  // namespace pidloc
