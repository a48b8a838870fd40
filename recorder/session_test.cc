#include "recorder/session.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/random.h"
#include "core/test_util.h"
#include "recording/recording_check.h"
#include "recording/recording_reader.h"

namespace vrg {
namespace {

SessionOptions Small(const std::string& out, std::vector<uint64_t> seeds) {
  SessionOptions o;
  o.task = Task::kFolding;
  for (uint64_t s : seeds) o.queue.push_back({Category::kTop, s, ""});
  o.out_dir = out;
  o.target_vertices = 350;
  o.wall_clock_unix_ns = 0;
  return o;
}

int CountLines(const std::string& path, const std::string& needle) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.find(needle) != std::string::npos;
  return n;
}

TEST(Session, RecordsTheQueueAndResumes) {
  const std::string dir = testing::ScratchDir("session");
  const SessionOptions o = Small(dir, {1, 2});
  StatusOr<std::vector<EpisodeOutcome>> r = RunSession(o, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 2u);
  for (const EpisodeOutcome& e : *r) {
    EXPECT_EQ(e.status, "recorded") << e.error;
    EXPECT_GT(e.frames, 50);
    StatusOr<CheckReport> c = CheckRecording(e.path);
    ASSERT_TRUE(c.ok());
    EXPECT_TRUE(c->ok());
  }
  EXPECT_EQ((*r)[0].episode_id, "folding_Top_000001");
  // Folding episodes run with the task's layer thickness, stored in the header.
  StatusOr<std::unique_ptr<RecordingReader>> rec = RecordingReader::Open((*r)[0].path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ((*rec)->header().sim.self_collision_thickness_m, kFoldingLayerThicknessM);
  EXPECT_EQ((*r)[1].path, dir + "/folding_Top_000002.vrgrec");

  // Again: both are complete, so both are skipped with their metrics read back.
  r = RunSession(o, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[0].status, "skipped");
  EXPECT_EQ((*r)[1].status, "skipped");
  EXPECT_TRUE((*r)[1].metrics.contains("coverage_final"));

  // An unfinished file (cut mid-way) is kept aside and the episode recorded again.
  const std::string p = (*r)[1].path;
  ASSERT_EQ(::truncate(p.c_str(), 100000), 0);
  r = RunSession(o, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[0].status, "skipped");
  EXPECT_EQ((*r)[1].status, "recorded");
  EXPECT_EQ((*r)[1].moved_aside, dir + "/folding_Top_000002.interrupted-1.vrgrec");
  StatusOr<CheckReport> aside = CheckRecording((*r)[1].moved_aside);
  ASSERT_TRUE(aside.ok());
  EXPECT_FALSE(aside->complete);
  EXPECT_GT(aside->frames, 0);

  EXPECT_EQ(CountLines(dir + "/session.jsonl", "\"session_start\""), 3);
  EXPECT_EQ(CountLines(dir + "/session.jsonl", "\"status\":\"skipped\""), 3);
}

TEST(Session, RejectsBadOptions) {
  SessionOptions o = Small(testing::ScratchDir("session_bad"), {1});
  o.pilot_id = "../../evil";
  EXPECT_FALSE(RunSession(o, nullptr).ok());
  o = Small(testing::ScratchDir("session_bad"), {});
  EXPECT_FALSE(RunSession(o, nullptr).ok());
  o = Small(testing::ScratchDir("session_bad"), {1});
  o.pilot = "telepathy";
  EXPECT_FALSE(RunSession(o, nullptr).ok());
}

// SIGKILL the recorder at random moments: every file passes check or recover salvages every
// complete frame, and at most ~0.5 s (13 frames at 25 Hz) of what the recorder had logged is lost.
TEST(Session, SurvivesSigkillAtRandomMoments) {
  Rng rng(2024);
  int killed = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::string dir = testing::ScratchDir("session_kill_" + std::to_string(trial));
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const int64_t kill_after = 5 + static_cast<int64_t>(rng.UniformInt(200));
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      const SessionOptions o = Small(dir, {static_cast<uint64_t>(trial + 1)});
      (void)RunSession(o, nullptr, [&](int64_t frame) {
        const int64_t v = frame;
        if (::write(fds[1], &v, sizeof(v)) != sizeof(v)) ::_exit(9);
      });
      ::_exit(0);
    }
    ::close(fds[1]);
    int64_t last = -1, v = 0;
    while (last < kill_after && ::read(fds[0], &v, sizeof(v)) == sizeof(v)) last = v;
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(fds[0]);
    const std::string path = dir + "/folding_Top_" +
                             std::string(6 - std::to_string(trial + 1).size(), '0') +
                             std::to_string(trial + 1) + ".vrgrec";
    StatusOr<CheckReport> c = CheckRecording(path);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    if (c->ok()) continue;  // finished before the kill
    ++killed;
    const std::string out = path + ".recovered";
    StatusOr<RecoverReport> rec = RecoverRecording(path, out);
    ASSERT_TRUE(rec.ok()) << rec.status().ToString();
    EXPECT_EQ(rec->frames, c->frames) << "trial " << trial;
    EXPECT_GE(rec->frames, last + 1 - 13) << "trial " << trial << ": logged " << last + 1;
    StatusOr<CheckReport> again = CheckRecording(out);
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(again->ok()) << again->problems[0].message;
  }
  EXPECT_GE(killed, 8);  // the kills land mid-episode (an episode logs ~300 frames)
}

// Out of space while writing (RLIMIT_FSIZE): a clear error naming the file, and what was written
// stays recoverable.
TEST(Session, FileSizeLimitIsAClearErrorAndRecoverable) {
  const std::string dir = testing::ScratchDir("session_fsize");
  const std::string path = dir + "/folding_Top_000001.vrgrec";
  const std::string msg = dir + "/error.txt";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = {400 * 1024, 400 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    StatusOr<std::vector<EpisodeOutcome>> r = RunSession(Small(dir, {1}), nullptr);
    if (!r.ok() || r->size() != 1 || (*r)[0].status != "failed") ::_exit(4);
    std::ofstream(msg) << (*r)[0].error;
    ::_exit(3);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 3);
  std::ifstream in(msg);
  std::string error((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(error.find(path + ": byte "), std::string::npos) << error;
  EXPECT_NE(error.find("File too large"), std::string::npos) << error;
  StatusOr<RecoverReport> rec = RecoverRecording(path, dir + "/recovered.vrgrec");
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_GT(rec->frames, 3);
}

}  // namespace
}  // namespace vrg
