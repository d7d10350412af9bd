// Progress bars: the line format and time-left estimate with real values, the redraw
// throttle on a fake clock, and the command line's --progress / --quiet on stderr.
#include "pipeline/cli/progress.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "seams/mesh/errors.h"

namespace {

namespace fs = std::filesystem;
using cli::format_duration;
using cli::progress_line;

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(SecondsLeft, ConstantRate) {
  EXPECT_DOUBLE_EQ(cli::seconds_left(0.25, 10.0), 30.0);
  EXPECT_DOUBLE_EQ(cli::seconds_left(0.5, 7.0), 7.0);
  EXPECT_DOUBLE_EQ(cli::seconds_left(1.0, 7.0), 0.0);
  EXPECT_DOUBLE_EQ(cli::seconds_left(2.0, 7.0), 0.0);  // clamped to done
  EXPECT_LT(cli::seconds_left(0.0, 3.0), 0.0);          // unknown
}

TEST(FormatDuration, Units) {
  EXPECT_EQ(format_duration(0.0), "0.0 s");
  EXPECT_EQ(format_duration(3.24), "3.2 s");
  EXPECT_EQ(format_duration(9.96), "10 s");
  EXPECT_EQ(format_duration(30.0), "30 s");
  EXPECT_EQ(format_duration(59.4), "59 s");
  EXPECT_EQ(format_duration(59.6), "1 min 00 s");
  EXPECT_EQ(format_duration(125.0), "2 min 05 s");
  EXPECT_EQ(format_duration(3725.0), "1 h 02 min");
  EXPECT_EQ(format_duration(-1.0), "?");
}

TEST(ProgressLine, PercentAndTimeLeft) {
  // 25% after 10 s: 30 s left; 6 of the 24 bar characters done.
  EXPECT_EQ(progress_line("flatten", 0.25, 10.0), "flatten    [######------------------]  25%  30 s left");
  // The percent is floored: 99.9% is not yet 100%.
  EXPECT_EQ(progress_line("refine", 0.999, 99.9), "refine     [#######################-]  99%  0.1 s left");
  // Done: the time spent replaces the time left.
  EXPECT_EQ(progress_line("pack", 1.0, 3.24), "pack       [########################] 100%  3.2 s");
  EXPECT_EQ(progress_line("bake", 1.7, 2.0, 4), "bake       [####] 100%  2.0 s");
  // Too early for an estimate: no time left shown.
  EXPECT_EQ(progress_line("seams", 0.5, 0.2, 4), "seams      [##--]  50%");
  EXPECT_EQ(progress_line("seams", 0.005, 20.0, 4), "seams      [----]   0%");
  // A stage name longer than the column is kept whole.
  EXPECT_EQ(progress_line("flatten #12", 0.5, 60.0, 2), "flatten #12 [#-]  50%  1 min 00 s left");
}

TEST(ProgressMode, ParseAndDecide) {
  using cli::ProgressMode;
  for (ProgressMode m : {ProgressMode::automatic, ProgressMode::always, ProgressMode::never})
    EXPECT_EQ(cli::parse_progress_mode(cli::to_string(m)), m);
  EXPECT_THROW(cli::parse_progress_mode("sometimes"), mesh::InvalidInput);
  EXPECT_TRUE(cli::progress_enabled(ProgressMode::automatic, true));
  EXPECT_FALSE(cli::progress_enabled(ProgressMode::automatic, false));
  EXPECT_TRUE(cli::progress_enabled(ProgressMode::always, false));
  EXPECT_FALSE(cli::progress_enabled(ProgressMode::never, true));
}

// A clock the test advances by hand.
struct FakeClock {
  double t = 100.0;
  cli::ProgressOptions options(double min_interval) {
    cli::ProgressOptions o;
    o.min_interval = min_interval;
    o.bar_width = 4;
    o.clock = [this] { return t; };
    return o;
  }
};

TEST(Progress, ThrottlesRedrawsAndEndsEachStageAt100) {
  FakeClock clock;
  std::ostringstream out;
  {
    cli::Progress progress(out, clock.options(0.5));
    progress.start("flatten");           // draw 1 (0%)
    clock.t += 0.1;
    progress.update(0.1);                // throttled
    clock.t += 0.1;
    progress.update(0.2);                // throttled
    clock.t += 0.8;                      // 1 s in
    progress.update(0.25);               // draw 2: 25% after 1 s, 3.0 s left
    clock.t += 0.1;
    progress.update(1.0);                // draw 3: 100% is never throttled
    clock.t += 1.0;
    progress.start("pack");              // finish flatten (draw 4), draw 5
    clock.t += 2.0;
    progress.finish();                   // draw 6
    progress.start("bake");              // draw 7
  }                                      // destructor: a newline, no 100% (bake failed)
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\r"), 7);
  EXPECT_EQ(count(text, "\n"), 3);       // one line per stage
  EXPECT_EQ(count(text, "100%"), 3);     // flatten (update and finish), pack
  EXPECT_NE(text.find("flatten    [#---]  25%  3.0 s left"), std::string::npos);
  EXPECT_EQ(text.find(" 10%"), std::string::npos);
  EXPECT_NE(text.find("flatten    [####] 100%  2.1 s\x1b[K\n"), std::string::npos);
  EXPECT_NE(text.find("pack       [####] 100%  2.0 s\x1b[K\n"), std::string::npos);
}

TEST(Progress, TheBarNeverMovesBack) {
  FakeClock clock;
  std::ostringstream out;
  cli::Progress progress(out, clock.options(0.0));
  progress.start("flatten");
  clock.t += 1.0;
  progress.update(0.5);
  clock.t += 1.0;
  progress.update(0.25);  // lower: not drawn, the line stays at 50%
  clock.t += 1.0;
  progress.update(0.75);
  progress.finish();
  const std::string text = out.str();
  EXPECT_EQ(text.find(" 25%"), std::string::npos);
  EXPECT_NE(text.find("flatten    [##--]  50%  1.0 s left"), std::string::npos);
  EXPECT_NE(text.find("flatten    [###-]  75%  1.0 s left"), std::string::npos);
  EXPECT_NE(text.find("flatten    [####] 100%  3.0 s"), std::string::npos);
  EXPECT_EQ(count(text, "\n"), 1);  // one line for the stage
}

TEST(Progress, MessagesAndDisabled) {
  FakeClock clock;
  std::ostringstream out;
  cli::Progress progress(out, clock.options(0.0));
  progress.message("[1/2] a.glb done");
  EXPECT_EQ(out.str(), "[1/2] a.glb done\n");
  progress.update(0.5);  // no stage: nothing
  EXPECT_EQ(out.str(), "[1/2] a.glb done\n");
  progress.start("pack");
  clock.t += 1.5;
  progress.message("report run 2");  // the stage before it ends there
  progress.update(0.5);              // no stage any more: nothing
  EXPECT_EQ(out.str(), "[1/2] a.glb done\n\rpack       [----]   0%\x1b[K\rpack       [####] 100%  1.5 s\x1b[K\n"
                       "report run 2\n");

  std::ostringstream quiet;
  cli::ProgressOptions off = clock.options(0.0);
  off.enabled = false;
  {
    cli::Progress none(quiet, off);
    none.start("flatten");
    EXPECT_TRUE(none.callback()(0.5));
    none.message("x");
  }
  EXPECT_EQ(quiet.str(), "");
}

// The command line, stderr captured into a file (not a terminal).
struct Captured {
  int code = -1;
  std::string err;
};

Captured run_texflat(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string command = std::string(TEXFLAT_BINARY) + " " + args + " > /dev/null 2> " + err.string();
  const int status = std::system(command.c_str());
  Captured c;
  c.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  c.err = text.str();
  return c;
}

class ProgressCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("texflat_progress_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(run_texflat("sample " + path("spiky.glb") + " --subdivisions 3", dir_).code, 0);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// "flatten    [########################] 100%": a stage's finished line, without its time.
std::string done_line(const std::string& stage) {
  const std::string line = progress_line(stage, 1.0, 0.0);
  return line.substr(0, line.find("100%") + 4);
}

bool has_bar(const std::string& err) { return err.find('\r') != std::string::npos || err.find("%") != std::string::npos; }

TEST_F(ProgressCli, NoBarWhenStderrIsAFile) {
  const Captured run = run_texflat(path("spiky.glb") + " -o " + path("a.glb") + " --resolution 256", dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_FALSE(has_bar(run.err)) << run.err;
  EXPECT_NE(run.err.find("faces 1280, selected nodes 6,"), std::string::npos) << run.err;  // the summary stays

  const Captured flat = run_texflat("flatten " + path("spiky.glb") + " -o " + path("f.glb"), dir_);
  ASSERT_EQ(flat.code, 0) << flat.err;
  EXPECT_EQ(flat.err, "");
}

TEST_F(ProgressCli, AutoDrawsOnATerminal) {
  // util-linux `script` runs the command on a pseudo-terminal and copies what it shows.
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no `script` to make a terminal";
  const fs::path log = dir_ / "terminal.txt";
  const std::string command = std::string(TEXFLAT_BINARY) + " flatten " + path("spiky.glb") + " -o " + path("t.glb");
  ASSERT_EQ(std::system(("script -qec '" + command + "' /dev/null > " + log.string()).c_str()), 0);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  for (const char* stage : {"load", "prepare", "seams", "flatten", "write"})
    EXPECT_EQ(count(text.str(), done_line(stage)), 1) << stage << "\n" << text.str();
}

TEST_F(ProgressCli, ForcedBarReachesOneHundredPercentPerStage) {
  const Captured flat =
      run_texflat("flatten " + path("spiky.glb") + " -o " + path("f.glb") + " --progress always --refine", dir_);
  ASSERT_EQ(flat.code, 0) << flat.err;
  for (const char* stage : {"load", "prepare", "seams", "flatten", "refine", "write"})
    EXPECT_EQ(count(flat.err, done_line(stage)), 1) << stage << "\n" << flat.err;

  const Captured run = run_texflat(path("spiky.glb") + " -o " + path("a.glb") + " --resolution 256 --progress=always", dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* stage : {"flatten ", "refine ", "pack ", "bake "})
    EXPECT_NE(run.err.find(std::string(stage)), std::string::npos) << run.err;
  EXPECT_GE(count(run.err, "] 100%"), 7) << run.err;  // load prepare seams flatten refine pack bake write

  // --quiet wins over nothing, --progress never over a terminal: no bar.
  const Captured quiet = run_texflat(path("spiky.glb") + " -o " + path("b.glb") + " --resolution 256 --quiet", dir_);
  ASSERT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(run_texflat("flatten " + path("spiky.glb") + " -o " + path("g.glb") + " --progress sometimes", dir_).code, 2);
}

TEST_F(ProgressCli, BatchPrintsOneLinePerAsset) {
  // Small models (80 faces): the 2048-texel bake of each asset is most of the time.
  ASSERT_EQ(run_texflat("sample " + path("small.glb") + " --subdivisions 1", dir_).code, 0);
  fs::copy_file(path("small.glb"), path("second.glb"));
  const Captured batch = run_texflat("batch " + path("small.glb") + " " + path("second.glb") + " " + path("missing.glb") +
                                         " -o " + path("out") + " --no-refine --progress always",
                                     dir_);
  EXPECT_EQ(batch.code, 2);  // one input failed
  EXPECT_EQ(count(batch.err, "\n"), 3) << batch.err;
  EXPECT_NE(batch.err.find("] small.glb done in "), std::string::npos) << batch.err;
  EXPECT_NE(batch.err.find("] second.glb done"), std::string::npos) << batch.err;
  EXPECT_NE(batch.err.find("] missing.glb failed"), std::string::npos) << batch.err;
  EXPECT_NE(batch.err.find("[3/3]"), std::string::npos) << batch.err;

  const Captured quiet = run_texflat("batch " + path("small.glb") + " -o " + path("out") + " --force", dir_);
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
}

}  // namespace
