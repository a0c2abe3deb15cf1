#pragma once
// A progress bar for long work on stderr: count, rate, ETA. On a terminal it redraws one line;
// in a log (CI, a pipe) it prints a line every 10 %, and at least once a minute so that a
// time-budgeted run (pidloc train's max_minutes) still shows its rate, so logs stay short.
//
//   ProgressBar bar("simulate", frames, "frames");
//   for (...) { ...; bar.advance(); }
//   bar.finish();

#include <chrono>
#include <cstddef>
#include <string>

namespace pidloc {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, std::string unit = "it");
  ~ProgressBar();

  void advance(std::size_t steps = 1);
  // Work finished before this process (a resumed run): shown in the count, kept out of the rate
  // and the ETA, which are this process's own.
  void resumeAt(std::size_t done);
  // Extra text shown after the rate, e.g. "loss 0.231".
  void setStatus(std::string status);
  void finish();

  std::size_t done() const { return done_; }
  double elapsedSeconds() const;
  // Pure formatting, exposed for tests: "label  42/100 [=====>    ] 12.3 frames/s ETA 0:05".
  // The rate counts the work after `resumed_at`.
  static std::string format(const std::string& label, std::size_t done, std::size_t total,
                            const std::string& unit, double elapsed_s, const std::string& status,
                            int width = 30, std::size_t resumed_at = 0);

 private:
  void draw(bool force);

  std::string label_, unit_, status_;
  std::size_t total_, done_ = 0, resumed_at_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool interactive_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::size_t last_drawn_ = std::size_t(-1);
};

}  // namespace pidloc
