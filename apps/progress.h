// A one-line progress report on stderr, e.g.
//   synth: rendered 120/400 images (35.2 img/s, ETA 8 s)
// On a terminal the line is redrawn in place with '\r' (at most 10 times a second); otherwise
// (a log file, a pipe) a full line is printed at every 10 % and at least every 30 s, so
// logs stay short. finish() prints the final line with the total time. A rate and an ETA are
// shown only once kMeasurable seconds have passed (before, "--"): a rate over microseconds
// ("2688172.0 img/s") says nothing.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include <unistd.h>

#include <fmt/format.h>

namespace geomloss::apps {

class ProgressLine {
 public:
  static constexpr double kMeasurable = 0.5;  // seconds before a rate means anything

  // "<prefix>: <verb> done/total <unit> (<rate> <rate_unit>, ETA ...)".
  ProgressLine(std::string prefix, std::string verb, std::string unit, std::string rate_unit,
               std::size_t total, bool enabled = true)
      : prefix_(std::move(prefix)),
        verb_(std::move(verb)),
        unit_(std::move(unit)),
        rate_unit_(std::move(rate_unit)),
        total_(total),
        enabled_(enabled),
        tty_(isatty(fileno(stderr)) != 0),
        start_(Clock::now()),
        last_(start_) {}

  // Work already done before this process started (a resumed run): rates and the ETA count
  // only what this process does.
  void set_start(std::size_t done_at_start) { start_done_ = done_at_start; }

  // Reports `done` items; `detail` (e.g. "loss 3.21, s_x 0.41") is shown after the count.
  // Not thread-safe (callers serialise).
  void update(std::size_t done, std::string detail = "") {
    if (!enabled_ || finished_) return;
    detail_ = std::move(detail);
    if (done >= total_) {
      finish();
      return;
    }
    const auto now = Clock::now();
    if (tty_) {
      if (now - last_ < std::chrono::milliseconds(100)) return;
      last_ = now;
      std::fprintf(stderr, "\r%s\033[K", line(done, now).c_str());
    } else {
      const std::size_t decile = total_ == 0 ? 10 : done * 10 / total_;
      if (decile <= last_decile_ && now - last_ < std::chrono::seconds(30)) return;
      last_decile_ = decile;
      last_ = now;
      std::fprintf(stderr, "%s\n", line(done, now).c_str());
    }
    std::fflush(stderr);
  }

  // The final line ("... in 11.4 s"); idempotent.
  void finish() {
    if (!enabled_ || finished_) return;
    finished_ = true;
    const double s = seconds(Clock::now());
    const std::string rate =
        s >= kMeasurable ? fmt::format("{:.1f} {}", static_cast<double>(total_ - start_done_) / s, rate_unit_)
                         : "-- " + rate_unit_;
    std::fprintf(stderr, "%s%s: %s %zu %s in %.1f s (%s)\n", tty_ ? "\r\033[K" : "", prefix_.c_str(),
                 verb_.c_str(), total_, unit_.c_str(), s, rate.c_str());
    std::fflush(stderr);
  }

  double elapsed_seconds() const { return seconds(Clock::now()); }

 private:
  using Clock = std::chrono::steady_clock;

  double seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - start_).count(); }

  static std::string duration_text(double s) {
    const long n = static_cast<long>(s + 0.5);
    if (n < 120) return fmt::format("{} s", n);
    if (n < 7200) return fmt::format("{} min {} s", n / 60, n % 60);
    return fmt::format("{} h {} min", n / 3600, n % 3600 / 60);
  }

  std::string line(std::size_t done, Clock::time_point now) const {
    const double s = seconds(now);
    const double rate = s >= kMeasurable && done > start_done_ ? static_cast<double>(done - start_done_) / s : 0.0;
    const std::string rate_text = rate > 0 ? fmt::format("{:.1f} {}", rate, rate_unit_) : "-- " + rate_unit_;
    const std::string eta =
        rate > 0 ? "ETA " + duration_text(static_cast<double>(total_ - done) / rate) : std::string("ETA --");
    return fmt::format("{}: {} {}/{} {}{}{} ({}, {})", prefix_, verb_, done, total_, unit_,
                       detail_.empty() ? "" : ", ", detail_, rate_text, eta);
  }

  std::string prefix_, verb_, unit_, rate_unit_, detail_;
  std::size_t total_;
  bool enabled_;
  bool tty_;
  Clock::time_point start_, last_;
  std::size_t last_decile_ = 0;
  std::size_t start_done_ = 0;
  bool finished_ = false;
};

}  // namespace geomloss::apps
