// libFuzzer target: the recording reader (recording/): the preamble, header (JSON, schema
// fields, garment arrays, content hash), input and frame records, footer and trailer, through
// RecordingReader::Open and every record, ScanRecording, CheckRecording and RecoverRecording.
// The input is the file's bytes.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_tree.h"
#include "recording/recording_check.h"
#include "recording/recording_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vrg::fuzz::FileTree files("a.vrgrec", data, size);
  const std::string path = files.root() + "/a.vrgrec";
  auto reader = vrg::RecordingReader::Open(path);
  if (reader.ok()) {
    vrg::RecordingReader::Cursor c = (*reader)->FirstRecord();
    for (int k = 0; k < 100000; ++k) {
      auto r = (*reader)->NextRecord(&c);
      if (!r.ok() || !*r) break;
    }
    for (int64_t i = 0; i < (*reader)->frames() && i < 64; ++i) (void)(*reader)->ReadFrame(i);
    (void)(*reader)->episode_metrics();
  }
  (void)vrg::CheckRecording(path);
  (void)vrg::RecoverRecording(path, files.root() + "/b.vrgrec");
  return 0;
}
