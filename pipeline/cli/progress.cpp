#include "pipeline/cli/progress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "seams/mesh/errors.h"

namespace cli {
namespace {

// Below this fraction done or this many seconds, a rate estimate is noise.
constexpr double kMinFractionForEstimate = 0.01;
constexpr double kMinSecondsForEstimate = 0.5;
constexpr int kStageWidth = 10;

std::string printf_string(const char* format, double a, double b = 0.0) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, a, b);
  return buffer;
}

}  // namespace

double seconds_left(double fraction, double elapsed) {
  if (!(fraction > 0.0)) return -1.0;
  fraction = std::min(fraction, 1.0);
  return elapsed * (1.0 - fraction) / fraction;
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0.0)) return "?";
  if (seconds < 9.95) return printf_string("%.1f s", seconds);
  const long s = std::lround(seconds);
  if (s < 60) return std::to_string(s) + " s";
  if (s < 3600) return printf_string("%.0f min %02.0f s", double(s / 60), double(s % 60));
  const long m = std::lround(seconds / 60.0);
  return printf_string("%.0f h %02.0f min", double(m / 60), double(m % 60));
}

std::string progress_line(const std::string& stage, double fraction, double elapsed, int bar_width) {
  fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  bar_width = std::max(bar_width, 1);
  std::string line = stage;
  if (static_cast<int>(line.size()) < kStageWidth) line.resize(kStageWidth, ' ');
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  line += " [" + std::string(filled, '#') + std::string(bar_width - filled, '-') + "] ";
  const int percent = static_cast<int>(std::floor(100.0 * fraction));
  line += printf_string("%3.0f%%", percent);
  if (fraction >= 1.0) {
    line += "  " + format_duration(elapsed);
  } else if (fraction >= kMinFractionForEstimate && elapsed >= kMinSecondsForEstimate) {
    line += "  " + format_duration(seconds_left(fraction, elapsed)) + " left";
  }
  return line;
}

std::string to_string(ProgressMode mode) {
  switch (mode) {
    case ProgressMode::automatic: return "auto";
    case ProgressMode::always: return "always";
    case ProgressMode::never: return "never";
  }
  return "unknown";
}

ProgressMode parse_progress_mode(const std::string& text) {
  for (ProgressMode mode : {ProgressMode::automatic, ProgressMode::always, ProgressMode::never})
    if (text == to_string(mode)) return mode;
  throw mesh::InvalidInput("--progress: '" + text + "' is not auto, always or never");
}

bool progress_enabled(ProgressMode mode, bool is_terminal) {
  switch (mode) {
    case ProgressMode::automatic: return is_terminal;
    case ProgressMode::always: return true;
    case ProgressMode::never: return false;
  }
  return false;
}

Progress::Progress(std::ostream& out, ProgressOptions options) : out_(out), options_(std::move(options)) {}

Progress::~Progress() {
  if (options_.enabled && !stage_.empty()) out_ << '\n' << std::flush;
}

double Progress::now() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Progress::draw_locked(double fraction) {
  const double t = now();
  fraction_ = fraction;
  last_draw_ = t;
  out_ << '\r' << progress_line(stage_, fraction, t - begin_, options_.bar_width) << "\x1b[K" << std::flush;
}

void Progress::finish_locked() {
  if (stage_.empty()) return;
  draw_locked(1.0);
  out_ << '\n' << std::flush;
  stage_.clear();
}

void Progress::start(const std::string& stage) {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  finish_locked();
  stage_ = stage;
  begin_ = now();
  draw_locked(0.0);
}

bool Progress::update(double fraction) {
  if (!options_.enabled) return true;
  std::lock_guard<std::mutex> lock(mutex_);
  if (stage_.empty()) return true;
  fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  if (fraction < fraction_) return true;  // never backwards
  if (fraction >= 1.0 || now() - last_draw_ >= options_.min_interval) draw_locked(fraction);
  else fraction_ = fraction;
  return true;
}

void Progress::finish() {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  finish_locked();
}

void Progress::message(const std::string& line) {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  finish_locked();
  out_ << line << '\n' << std::flush;
}

std::function<bool(double)> Progress::callback() {
  return [this](double fraction) { return update(fraction); };
}

}  // namespace cli
