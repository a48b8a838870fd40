// The storage benchmark: what the render store's compression costs and saves. A flattening
// episode of a 2,000-vertex Tshirt recorded by the scripted volunteer (the demo's, seed 0), the
// first `frames` of it rendered at 10 fps (4 views of 640x480, 30,000 points), then every chunk of
// that store compressed again with each blosc codec, one thread, in the same run: bytes, compress
// and decompress time per frame, each as a ratio to the default (lz4 level 1, byte shuffle). Also
// the lossy alternative for depth, float16, with its error. Usage: storage_bench [frames]
// (default 30).
#include <blosc.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "core/time.h"
#include "recorder/episode_recorder.h"
#include "render/render_store.h"
#include "render/render_store_layout.h"

namespace vrg {
namespace {

struct Chunk {
  std::string array;
  size_t typesize = 1;
  std::string bytes;
};

struct Result {
  double bytes = 0, compress_s = 0, decompress_s = 0;
  std::map<std::string, double> bytes_by_array;
};

Result Measure(const std::vector<Chunk>& chunks, const BloscCodec& c) {
  Result r;
  std::string out, back;
  for (const Chunk& ch : chunks) {
    out.resize(ch.bytes.size() + BLOSC_MAX_OVERHEAD);
    const int64_t t0 = MonotonicNowNs();
    const int n =
        blosc_compress_ctx(c.clevel, c.shuffle, ch.typesize, ch.bytes.size(), ch.bytes.data(),
                           out.data(), out.size(), c.cname.c_str(), 0, 1);
    const int64_t t1 = MonotonicNowNs();
    back.resize(ch.bytes.size());
    blosc_decompress_ctx(out.data(), back.data(), back.size(), 1);
    const int64_t t2 = MonotonicNowNs();
    r.bytes += n;
    r.bytes_by_array[ch.array] += n;
    r.compress_s += NsToSeconds(t1 - t0);
    r.decompress_s += NsToSeconds(t2 - t1);
  }
  return r;
}

// Every chunk of the group's compressed arrays, decompressed.
StatusOr<std::vector<Chunk>> LoadChunks(const ZarrStore& store, const std::string& group,
                                        int64_t frames) {
  std::vector<Chunk> chunks;
  for (const RenderArrayInfo& info : RenderStoreArrays()) {
    if (!info.per_frame || info.optional) continue;
    const std::string name = group + "/" + info.name;
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec spec, store.ReadArraySpec(name));
    if (!spec.compress) continue;
    std::vector<int64_t> index(spec.shape.size(), 0);
    const int64_t views = spec.shape.size() >= 4 && spec.chunks[1] == 1 ? spec.shape[1] : 1;
    for (int64_t k = 0; k < frames; ++k) {
      for (int64_t v = 0; v < views; ++v) {
        index[0] = k;
        if (views > 1) index[1] = v;
        VRG_ASSIGN_OR_RETURN(std::string bytes, store.ReadChunk(name, spec, index));
        chunks.push_back({info.name, ZarrDtypeSize(spec.dtype), std::move(bytes)});
      }
    }
  }
  return chunks;
}

// The demo's flattening episode recorded and rendered into DIR/renders.zarr; its frame count.
StatusOr<int64_t> RecordAndRender(const std::string& dir, const std::string& episode) {
  VolunteerOptions vo;
  vo.task = Task::kFlattening;
  vo.garment.category = Category::kTshirt;
  vo.sim = DefaultEpisodeSimOptions(Category::kTshirt, vo.task);
  EpisodeRecorderOptions ro;
  ro.path = dir + "/" + episode + ".vrgrec";
  ro.episode_id = episode;
  ro.task = "flattening";
  ro.wall_clock_unix_ns = 0;
  {
    EpisodeRecorder rec(ro, nullptr);
    VRG_RETURN_IF_ERROR(RunEpisode(vo, &rec).status());
  }
  VRG_ASSIGN_OR_RETURN(const ZarrStore store, ZarrStore::Open(dir + "/renders.zarr"));
  VRG_ASSIGN_OR_RETURN(const RenderReport r,
                       RenderRecording(ro.path, *LoadRig("vrfolding"), *LoadLights("default"),
                                       RenderJobOptions(), store, nullptr));
  return r.frames;
}

int Main(int frames) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir =
      std::string(tmp ? tmp : "/tmp") + "/vrg_storage_bench_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string episode = "flattening_Tshirt_000000";
  StatusOr<int64_t> rendered = RecordAndRender(dir, episode);
  if (!rendered.ok()) return std::fprintf(stderr, "%s\n", rendered.status().message().c_str()), 1;
  frames = static_cast<int>(std::min<int64_t>(frames, *rendered));
  StatusOr<ZarrStore> store = ZarrStore::Open(dir + "/renders.zarr");
  StatusOr<std::vector<Chunk>> chunks = store.ok() ? LoadChunks(*store, episode, frames)
                                                   : StatusOr<std::vector<Chunk>>(store.status());
  if (!chunks.ok()) return std::fprintf(stderr, "%s\n", chunks.status().message().c_str()), 1;
  std::printf(
      "storage_bench: flattening Tshirt seed 0, 2000 vertices, %d frames at 10 fps, "
      "4 x 640x480, 1 thread; ratios to lz4 level 1 + byte shuffle in the same run\n",
      frames);
  const std::vector<BloscCodec> codecs = {
      {"lz4", 1, 1},  {"lz4", 5, 1},  {"lz4", 1, 2},  {"lz4hc", 5, 1}, {"blosclz", 5, 1},
      {"zstd", 1, 1}, {"zstd", 1, 2}, {"zstd", 3, 1}, {"zstd", 5, 1},  {"zlib", 5, 1}};
  Result base;
  std::printf("%-16s %10s %7s %11s %7s %13s %7s   %s\n", "codec", "MB/frame", "ratio",
              "compress ms", "ratio", "decompress ms", "ratio",
              "MB/frame: rgb depth mask nocs cloud+rest");
  for (size_t i = 0; i < codecs.size(); ++i) {
    const BloscCodec& c = codecs[i];
    const Result r = Measure(*chunks, c);
    if (i == 0) base = r;
    auto mb = [&](const char* a) {
      auto it = r.bytes_by_array.find(a);
      return it == r.bytes_by_array.end() ? 0.0 : 1e-6 * it->second / frames;
    };
    char name[32];
    std::snprintf(name, sizeof(name), "%s %d %s", c.cname.c_str(), c.clevel,
                  c.shuffle == 2 ? "bit" : "byte");
    const double rest = 1e-6 * r.bytes / frames - mb("rgb") - mb("depth") - mb("mask") - mb("nocs");
    std::printf("%-16s %10.3f %7.2f %11.2f %7.2f %13.2f %7.2f   %.3f %.3f %.3f %.3f %.3f\n", name,
                1e-6 * r.bytes / frames, r.bytes / base.bytes, 1e3 * r.compress_s / frames,
                r.compress_s / base.compress_s, 1e3 * r.decompress_s / frames,
                r.decompress_s / base.decompress_s, mb("rgb"), mb("depth"), mb("mask"), mb("nocs"),
                rest);
  }
  // Lossy: depth as float16.
  std::vector<Chunk> depth16;
  double max_err_mm = 0;
  for (const Chunk& ch : *chunks) {
    if (ch.array != "depth") continue;
    const size_t n = ch.bytes.size() / 4;
    std::vector<uint16_t> h(n);
    FloatsToHalves(reinterpret_cast<const float*>(ch.bytes.data()), n, h.data());
    for (size_t i = 0; i < n; ++i) {
      const float d = reinterpret_cast<const float*>(ch.bytes.data())[i];
      max_err_mm = std::max(max_err_mm, 1e3 * std::abs(double(HalfToFloat(h[i])) - d));
    }
    depth16.push_back({"depth", 2, std::string(reinterpret_cast<const char*>(h.data()), 2 * n)});
  }
  std::vector<Chunk> depth32;
  for (const Chunk& ch : *chunks)
    if (ch.array == "depth") depth32.push_back(ch);
  const Result d32 = Measure(depth32, codecs[0]), d16 = Measure(depth16, codecs[0]);
  std::printf(
      "depth as float16 (lz4 1 byte): %.3f MB/frame against %.3f (ratio %.2f), error up "
      "to %.2f mm\n",
      1e-6 * d16.bytes / frames, 1e-6 * d32.bytes / frames, d16.bytes / d32.bytes, max_err_mm);
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace vrg

int main(int argc, char** argv) { return vrg::Main(argc > 1 ? std::atoi(argv[1]) : 30); }
