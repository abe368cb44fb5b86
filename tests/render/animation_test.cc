// The animation of a run (covgame/render/animation.h): resampling to the
// frame rate, the encoded video, and the scratch files cleaned up.
#include "covgame/render/animation.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/run_fixture.h"

namespace covgame {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Installed;
using testing::Quoted;
using testing::ReadFile;
using testing::RunShell;
using testing::ScratchDir;
using testing::SharedRunDir;

TEST(InterpolateStateTest, ExactAtSamplesAndLinearBetween) {
  const RunData run = LoadRunDir(SharedRunDir());
  const GameState at_sample = InterpolateState(run, run.t[7]);
  EXPECT_EQ(at_sample.p[0], run.states[7].p[0]);
  const GameState between = InterpolateState(run, 0.5 * (run.t[7] + run.t[8]));
  EXPECT_TRUE(between.s[2].isApprox(0.5 * (run.states[7].s[2] + run.states[8].s[2]), 1e-14));
  // Clamped outside [t_0, t_final].
  EXPECT_EQ(InterpolateState(run, -5.0).p[1], run.states.front().p[1]);
  EXPECT_EQ(InterpolateState(run, 1e9).p[1], run.states.back().p[1]);
  // The series interpolate the same way.
  EXPECT_EQ(InterpolateSeries(run, run.H, run.t[7]), run.H[7]);
  EXPECT_NEAR(InterpolateSeries(run, run.H, 0.25 * run.t[7] + 0.75 * run.t[8]),
              0.25 * run.H[7] + 0.75 * run.H[8],
              1e-12 * run.H[7]);
}

// Runs ffprobe and returns its JSON report of the first video stream.
json Probe(const fs::path& video) {
  const testing::CommandResult probe = RunShell(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,nb_read_frames,pix_fmt:format=duration -of json " +
      Quoted(video));
  EXPECT_EQ(probe.exit_code, 0) << probe.output;
  return json::parse(probe.output, nullptr, false);
}

TEST(WriteAnimationTest, EncodesTheRequestedFramesAndCleansUp) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ASSERT_TRUE(Installed("ffprobe", "ffmpeg"));
  ScratchDir scratch;
  // Load the shared run before TMPDIR moves: under ctest each test is its own
  // process, so this call creates the shared run directory (under TMPDIR).
  const RunData run = LoadRunDir(SharedRunDir());
  // Frames go to TMPDIR; point it at an empty directory to check the cleanup.
  const fs::path tmp = scratch.path() / "tmp";
  fs::create_directories(tmp);
  const char* saved = std::getenv("TMPDIR");
  const std::string saved_tmp = saved ? saved : "";
  setenv("TMPDIR", tmp.c_str(), 1);

  AnimationOptions options;
  options.out_file = scratch.path() / "out" / "movie.mp4";
  options.fps = 10;
  options.duration = 2;
  options.gif = true;
  options.progress = false;
  options.width = 640;
  options.height = 360;
  const AnimationResult result = WriteAnimation(run, options);
  if (saved)
    setenv("TMPDIR", saved_tmp.c_str(), 1);
  else
    unsetenv("TMPDIR");

  EXPECT_EQ(result.frames, 20);
  ASSERT_TRUE(fs::exists(options.out_file));
  EXPECT_GT(fs::file_size(options.out_file), 10u * 1024u);
  const json report = Probe(options.out_file);
  ASSERT_TRUE(report.contains("streams") && !report["streams"].empty()) << report.dump();
  const json& stream = report["streams"][0];
  EXPECT_EQ(stream["width"], 640);
  EXPECT_EQ(stream["height"], 360);
  EXPECT_EQ(stream["pix_fmt"], "yuv420p");
  EXPECT_EQ(stream["codec_name"], result.codec == "libx264" ? "h264" : "mpeg4");
  EXPECT_EQ(std::stoi(stream["nb_read_frames"].get<std::string>()), 20);
  EXPECT_NEAR(std::stod(report["format"]["duration"].get<std::string>()), 2.0, 0.11);

  ASSERT_EQ(result.gif, scratch.path() / "out" / "movie.gif");
  EXPECT_TRUE(fs::exists(result.gif));
  EXPECT_EQ(ReadFile(result.gif).substr(0, 4), "GIF8");
  // No temporaries left: neither the frame directory nor partial outputs.
  for (const auto& entry : fs::directory_iterator(tmp))
    ADD_FAILURE() << "left behind: " << entry.path();
  for (const auto& entry : fs::directory_iterator(scratch.path() / "out")) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }
}

TEST(WriteAnimationTest, RejectsBadOptions) {
  const RunData run = LoadRunDir(SharedRunDir());
  AnimationOptions options;
  options.fps = 0;
  EXPECT_THROW(WriteAnimation(run, options), std::invalid_argument);
  options.fps = 30;
  options.width = 641;
  EXPECT_THROW(WriteAnimation(run, options), std::invalid_argument);
}

// The window: frames evenly spaced over [from, to], clamped to the run
// (t = 0 ... 30); a window that misses the run is an error.
TEST(AnimationFrameTimesTest, FramesSpanTheRequestedWindow) {
  const RunData run = LoadRunDir(SharedRunDir());
  AnimationOptions options;
  options.fps = 10;
  options.duration = 1.1;  // 11 frames
  options.t_from = 10.0;
  options.t_to = 20.0;
  const std::vector<double> t = AnimationFrameTimes(run, options);
  ASSERT_EQ(t.size(), 11u);
  for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(t[k], 10.0 + static_cast<double>(k), 1e-12);
  options.t_from = -100.0;  // clamped to the run's start
  options.t_to.reset();
  const std::vector<double> all = AnimationFrameTimes(run, options);
  EXPECT_EQ(all.front(), run.t.front());
  EXPECT_EQ(all.back(), run.t.back());
  options.t_from = 20.0;
  options.t_to = 10.0;
  EXPECT_THROW(AnimationFrameTimes(run, options), std::invalid_argument);
  options.t_from = 1e6;  // after the run's end
  options.t_to.reset();
  EXPECT_THROW(AnimationFrameTimes(run, options), std::invalid_argument);
  options.t_from.reset();
  options.trail = -1.0;
  EXPECT_THROW(WriteAnimation(run, options), std::invalid_argument);
}

// A short trail draws less than the whole path: the last frame of a
// one-frame video differs between --trail 2 and the full trail.
TEST(WriteAnimationTest, ShortTrailChangesTheFrame) {
  ASSERT_TRUE(Installed("gnuplot", "gnuplot-nox"));
  ASSERT_TRUE(Installed("ffmpeg", "ffmpeg"));
  ScratchDir scratch;
  const RunData run = LoadRunDir(SharedRunDir());
  AnimationOptions options;
  options.fps = 1;
  options.duration = 1;
  options.progress = false;
  options.width = 640;
  options.height = 360;
  std::vector<std::string> frames;
  for (const double trail : {0.0, 2.0, 0.0}) {
    options.trail = trail;
    options.out_file = scratch.path() / ("movie_" + std::to_string(frames.size()) + ".mp4");
    WriteAnimation(run, options);
    const fs::path png = scratch.path() / ("frame_" + std::to_string(frames.size()) + ".png");
    const testing::CommandResult decode = RunShell(
        "ffmpeg -v error -y -i " + Quoted(options.out_file) + " -frames:v 1 " + Quoted(png));
    ASSERT_EQ(decode.exit_code, 0) << decode.output;
    frames.push_back(ReadFile(png));
  }
  EXPECT_NE(frames[0], frames[1]) << "--trail 2 drew the same frame as the whole trail";
  EXPECT_EQ(frames[0], frames[2]) << "the same options drew different frames";
}

}  // namespace
}  // namespace covgame
