// Damaged recordings through the reader, check and recover, built with AddressSanitizer and
// UndefinedBehaviorSanitizer (see CMakeLists.txt): no input may crash, read out of bounds or hang;
// every damage is reported, never silently accepted.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "core/file_util.h"
#include "recording/recording_check.h"
#include "recording/recording_reader.h"
#include "recording/recording_test_util.h"
#include "recording/recording_writer.h"

namespace vrg {
namespace {

void Spit(const std::string& path, const std::string& data) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
}

TEST(RecordingFuzz, DamagedFilesNeverCrashAndAreReported) {
  const std::string dir = testing::ScratchDir("rec_fuzz");
  const std::string path = dir + "/good.vrgrec";
  const RecordingHeader h = testing::TestHeader(5);
  {
    auto w = RecordingWriter::Create(path, h, {});
    ASSERT_TRUE(w.ok());
    for (int i = 0; i < 8; ++i) {
      ASSERT_TRUE((*w)->AppendInput(testing::TestInput(i)).ok());
      ASSERT_TRUE((*w)->AppendFrame(testing::TestFrame(h, i)).ok());
    }
    ASSERT_TRUE((*w)->Close(nullptr).ok());
  }
  const std::string good = ReadFileToString(path).value();
  Rng rng(77);
  int reported = 0;
  const int kTrials = 300;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::string bytes = good;
    const int kind = trial % 5;
    if (kind == 0) {  // flip 1-8 random bytes
      const int n = 1 + static_cast<int>(rng.UniformInt(8));
      for (int k = 0; k < n; ++k)
        bytes[rng.UniformInt(bytes.size())] ^= static_cast<char>(1 + rng.UniformInt(255));
    } else if (kind == 1) {  // truncate
      bytes.resize(rng.UniformInt(bytes.size()));
    } else if (kind == 2) {  // insert garbage
      const size_t at = rng.UniformInt(bytes.size());
      std::string junk(1 + rng.UniformInt(64), '\0');
      for (char& c : junk) c = static_cast<char>(rng.UniformInt(256));
      bytes.insert(at, junk);
    } else if (kind == 3) {  // overwrite a 4-byte word with a huge or random value
      const size_t at = rng.UniformInt(bytes.size() - 4);
      const uint32_t v = rng.Bernoulli(0.5) ? 0xffffffffu : static_cast<uint32_t>(rng.NextU64());
      std::memcpy(&bytes[at], &v, 4);
    } else {  // duplicate a random span
      const size_t at = rng.UniformInt(bytes.size());
      const size_t n = rng.UniformInt(std::min<size_t>(4000, bytes.size() - at)) + 1;
      bytes.insert(at, bytes.substr(at, n));
    }
    if (bytes == good) continue;
    const std::string p = dir + "/t.vrgrec";
    const std::string out = dir + "/t.recovered.vrgrec";
    std::remove(out.c_str());
    Spit(p, bytes);
    auto r = RecordingReader::Open(p);
    if (r.ok()) {
      for (int64_t i = 0; i < (*r)->frames(); ++i) (void)(*r)->ReadFrame(i);
      (void)(*r)->ForEach([](const InputRecord*, const FrameRecord*) { return Status::Ok(); });
    } else {
      EXPECT_NE(r.status().message().find(p), std::string::npos) << r.status().message();
    }
    StatusOr<CheckReport> c = CheckRecording(p);
    if (!c.ok() || !c->ok()) ++reported;
    StatusOr<RecoverReport> rec = RecoverRecording(p, out);
    if (rec.ok()) {
      EXPECT_LE(rec->frames, 8);
      StatusOr<CheckReport> again = CheckRecording(out);
      ASSERT_TRUE(again.ok());
      EXPECT_TRUE(again->ok()) << again->problems[0].message;
    }
  }
  // Nearly every mutation is detected; a mutation can only pass when it is in a place no checksum
  // covers and no check reads (none exists in format 1 except bytes 12-15 of the preamble, the
  // reserved flags).
  EXPECT_GE(reported, kTrials * 95 / 100);
}

}  // namespace
}  // namespace vrg
