#pragma once
// Progress bars for the command line (issue 7): one line per stage with a bar, the percent
// done and the time left, redrawn in place. Stages never print: they call the `progress`
// callbacks of their options; the CLI forwards those to a Progress, which alone writes.
#include <functional>
#include <mutex>
#include <ostream>
#include <string>

namespace cli {

// Seconds left when `fraction` (in [0, 1]) of a stage took `elapsed` seconds, assuming a
// constant rate: elapsed * (1 - fraction) / fraction. Negative (unknown) when fraction <= 0.
double seconds_left(double fraction, double elapsed);

// "0.4 s" below 10 s with one decimal, "42 s", "2 min 05 s", "1 h 02 min" (rounded to the
// shown unit). Negative seconds give "?".
std::string format_duration(double seconds);

// One line, no newline:
//   "flatten   [#########---------------]  37%  12 s left"
// stage padded to 10 characters; the bar is `bar_width` characters of '#' (done) and '-';
// the percent is floor(100 * fraction) so 100% shows only when the stage is done
// (fraction >= 1, then the time spent replaces the time left: "100%  3.2 s").
// The time left is omitted (shown as "") while less than 1% is done or less than 0.5 s has
// passed, when an estimate would be noise. fraction is clamped to [0, 1].
std::string progress_line(const std::string& stage, double fraction, double elapsed, int bar_width = 24);

enum class ProgressMode { automatic, always, never };  // --progress auto|always|never
std::string to_string(ProgressMode mode);               // "auto", "always", "never"
// "auto" / "always" / "never"; throws mesh::InvalidInput naming the text otherwise.
ProgressMode parse_progress_mode(const std::string& text);
// Whether bars are drawn: always, never, or (automatic) when `is_terminal`.
bool progress_enabled(ProgressMode mode, bool is_terminal);

struct ProgressOptions {
  bool enabled = true;          // false: every call is a no-op, nothing is written
  double min_interval = 0.1;    // seconds between redraws of one stage's line
  int bar_width = 24;           // characters
  // Seconds on a monotonic clock; empty = std::chrono::steady_clock. Tests pass their own.
  std::function<double()> clock;
};

// Draws one stage at a time on `out`: start() begins a line, update() redraws it in place
// ('\r', the line, then ESC [K to clear what a longer line left) at most once per
// min_interval, and whenever the percent shown would reach 100;
// the next start() or finish() completes it at 100% with a newline. The bar only moves
// forward: a fraction below the last one is not drawn (pipeline::run reports each stage
// once, its rounds included, so that none comes). Thread-safe.
class Progress {
 public:
  Progress(std::ostream& out, ProgressOptions options = {});
  // Ends an unfinished line with a newline, without drawing it at 100% (the stage failed).
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void start(const std::string& stage);
  // Fraction of the current stage done, in [0, 1]; always returns true (never cancels), so
  // it can be a stage's `progress` callback directly.
  bool update(double fraction);
  void finish();
  // A whole line of its own (batch: one per asset; report: one per run). Completes the
  // current stage first, as start() does.
  void message(const std::string& line);
  // update() bound to this object, for the stages' std::function<bool(double)> callbacks.
  std::function<bool(double)> callback();
  bool enabled() const { return options_.enabled; }

 private:
  double now() const;
  void draw_locked(double fraction);
  void finish_locked();

  std::ostream& out_;
  ProgressOptions options_;
  std::mutex mutex_;
  std::string stage_;      // empty: no stage is drawn
  double begin_ = 0.0;     // clock() at the start of the line
  double last_draw_ = 0.0;
  double fraction_ = 0.0;  // last fraction given
};

}  // namespace cli
