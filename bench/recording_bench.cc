// The recording writer's cost on the VR loop and its output size: a 2,000-vertex Tshirt logged at
// 25 Hz with hand inputs changing every 1/240 s substep (the scripted volunteer's worst case), for
// `seconds` of recording time, repeated. Baseline in the same run: encoding the same records
// without the writer (the irreducible serialisation cost).
// Reports medians over repetitions; see docs/BENCHMARKS.md.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "core/random.h"
#include "core/time.h"
#include "recording/recording_writer.h"
#include "sim/cloth/hand_model.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

int64_t RssKb() {
  std::ifstream statm("/proc/self/statm");
  int64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

struct Run {
  double frame_ms_p50 = 0, frame_ms_p95 = 0, frame_ms_max = 0;
  double encode_ms_p50 = 0;
  double bytes_per_frame_record = 0, bytes_per_input_record = 0, bytes_per_s = 0;
  int64_t rss_growth_kb = 0;
};

// One repetition: `seconds` of records written to `path` (removed after), seeded by `rep`.
StatusOr<Run> RecordOnce(const RecordingHeader& h, const std::string& path, int rep,
                         double seconds) {
  const int64_t frame_ns = 40'000'000;
  const int64_t n = h.garment.vertex_count();
  std::remove(path.c_str());
  const int64_t rss0 = RssKb();
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<RecordingWriter> writer,
                       RecordingWriter::Create(path, h, {}));
  Rng rng(rep);
  std::vector<double> frame_ms, encode_ms;
  int inputs_since_frame = 0;
  FrameRecord f;
  f.positions.resize(n);
  size_t sink = 0;  // keeps the baseline's work observable
  int64_t t = 0, next_frame = 0, substep = 0, frames = 0, inputs = 0;
  int64_t interval_ns = 0;
  uint64_t input_bytes = 0, frame_bytes = 0;
  while (t < SecondsToNs(seconds)) {
    // One substep's input (the hands move every substep).
    InputRecord in;
    in.substep = substep;
    in.time_ns = t;
    for (int s = 0; s < 2; ++s) {
      Rigid3d wrist;
      wrist.translation = {rng.Uniform(-0.5, 0.5), 0.8, rng.Uniform(-0.3, 0.3)};
      in.hands[s] = MakeScriptedHand(static_cast<HandSide>(s), wrist, 0.02, t);
    }
    const uint64_t before = writer->bytes();
    int64_t start = MonotonicNowNs();
    VRG_RETURN_IF_ERROR(writer->AppendInput(in));
    interval_ns += MonotonicNowNs() - start;
    input_bytes += writer->bytes() - before;
    ++inputs;
    ++inputs_since_frame;
    ++substep;
    t = SecondsToNs(static_cast<double>(substep) * h.sim.substep_s);
    if (t >= next_frame) {
      for (int64_t i = 0; i < n; ++i)
        f.positions[i] = {static_cast<float>(rng.Uniform()), 0.6f, static_cast<float>(i)};
      f.time_ns = t;
      f.substep = substep;
      f.hands = in.hands;
      f.events_json = "[]";
      const uint64_t b = writer->bytes();
      start = MonotonicNowNs();
      VRG_RETURN_IF_ERROR(writer->AppendFrame(f));
      interval_ns += MonotonicNowNs() - start;
      frame_bytes += writer->bytes() - b;
      // Baseline: encoding the same records (frame + this frame's inputs) without the writer.
      start = MonotonicNowNs();
      size_t encoded = EncodeFrame(f).size();
      for (int k = 0; k < inputs_since_frame; ++k) encoded += EncodeInput(in).size();
      encode_ms.push_back(1e-6 * static_cast<double>(MonotonicNowNs() - start));
      sink += encoded;
      inputs_since_frame = 0;
      frame_ms.push_back(1e-6 * static_cast<double>(interval_ns));
      interval_ns = 0;
      ++frames;
      while (next_frame <= t) next_frame += frame_ns;
    }
  }
  VRG_RETURN_IF_ERROR(writer->Close(nullptr));
  Run r;
  r.frame_ms_p50 = Median(frame_ms);
  r.frame_ms_p95 = Percentile(frame_ms, 0.95);
  r.frame_ms_max = *std::max_element(frame_ms.begin(), frame_ms.end());
  r.encode_ms_p50 = Median(encode_ms);
  if (sink == 0) return Status::Internal("nothing encoded");
  r.bytes_per_frame_record = static_cast<double>(frame_bytes) / static_cast<double>(frames);
  r.bytes_per_input_record = static_cast<double>(input_bytes) / static_cast<double>(inputs);
  r.bytes_per_s = static_cast<double>(writer->bytes()) / seconds;
  r.rss_growth_kb = RssKb() - rss0;
  writer.reset();
  std::remove(path.c_str());
  return r;
}

void PrintRuns(const std::vector<Run>& runs, int64_t n, double seconds, int repetitions,
               const std::string& dir) {
  auto med = [&](double Run::*field) {
    std::vector<double> v;
    for (const Run& r : runs) v.push_back(r.*field);
    return Median(v);
  };
  std::vector<double> rss;
  for (const Run& r : runs) rss.push_back(static_cast<double>(r.rss_growth_kb));
  const double base = med(&Run::encode_ms_p50);
  std::printf(
      "recording_bench: Tshirt, %lld vertices, %.0f s of recording at 25 Hz frames + 240 Hz "
      "inputs, %d repetitions (medians), files in %s\n",
      static_cast<long long>(n), seconds, repetitions, dir.c_str());
  std::printf("%-46s %10s %8s\n", "", "value", "ratio");
  std::printf("%-46s %10.4f %8.2f\n", "encode_ms_p50 (baseline: same records, no I/O)", base, 1.0);
  std::printf("%-46s %10.4f %8.2f\n", "writer_ms_per_frame_p50 (frame + ~10 inputs)",
              med(&Run::frame_ms_p50), med(&Run::frame_ms_p50) / base);
  std::printf("%-46s %10.4f %8.2f\n", "writer_ms_per_frame_p95", med(&Run::frame_ms_p95),
              med(&Run::frame_ms_p95) / base);
  std::printf("%-46s %10.4f %8.2f\n", "writer_ms_per_frame_max (flush/fdatasync)",
              med(&Run::frame_ms_max), med(&Run::frame_ms_max) / base);
  std::printf("%-46s %10.0f\n", "bytes_per_frame_record", med(&Run::bytes_per_frame_record));
  std::printf("%-46s %10.0f\n", "bytes_per_input_record", med(&Run::bytes_per_input_record));
  std::printf("%-46s %10.2f\n", "MB_per_s", 1e-6 * med(&Run::bytes_per_s));
  std::printf("%-46s %10.2f\n", "GB_per_hour", 3600e-9 * med(&Run::bytes_per_s));
  std::printf("%-46s %10.0f\n", "rss_growth_kB over the run", Median(rss));
}

int Main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 60;
  GarmentOptions go;
  StatusOr<GarmentAsset> garment = MakeProceduralGarment(go);
  if (!garment.ok()) {
    std::fprintf(stderr, "recording_bench: %s\n", garment.status().message().c_str());
    return 1;
  }
  RecordingHeader h;
  h.episode_id = "bench";
  h.task = "folding";
  h.garment = *garment;
  h.sim = DefaultClothSimOptions(Category::kTshirt);
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = tmp ? tmp : "/tmp";
  std::vector<Run> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    const std::string path = dir + "/vrg_recording_bench_" + std::to_string(getpid()) + ".vrgrec";
    StatusOr<Run> run = RecordOnce(h, path, rep, seconds);
    if (!run.ok()) {
      std::fprintf(stderr, "recording_bench: %s\n", run.status().message().c_str());
      return 1;
    }
    runs.push_back(*run);
  }
  PrintRuns(runs, garment->vertex_count(), seconds, repetitions, dir);
  return 0;
}

}  // namespace
}  // namespace vrg

int main(int argc, char** argv) { return vrg::Main(argc, argv); }
