// `vrgarment export vrfolding|gltf`, `vrgarment split`, `vrgarment dataset info|check`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/commands.h"
#include "core/file_util.h"
#include "dataset/dataset_check.h"
#include "dataset/episode_gltf.h"
#include "dataset/splits.h"
#include "dataset/vrfolding_export.h"

namespace vrg {
namespace {

int RunExport(const std::vector<std::string>& stores, const std::string& out, int points,
              uint64_t seed, bool json) {
  ExportOptions o;
  o.points = points;
  o.seed = seed;
  const int64_t total = RenderedFrames(stores);  // for the progress line
  ProgressReporter progress(
      "export", total, "frames",
      {json ? ProgressReporter::Mode::kQuiet : ProgressReporter::Mode::kAuto});
  StatusOr<ExportReport> r = ExportVrFolding(stores, out, o, &progress);
  progress.Finish();
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    nlohmann::json j = r->ToJson();
    j["out"] = out;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %lld frames in %.1f s, %.1f MB (%.3f MB per frame)\n", out.c_str(),
              static_cast<long long>(r->frames), r->wall_s, 1e-6 * static_cast<double>(r->bytes),
              r->frames > 0 ? 1e-6 * static_cast<double>(r->bytes) / r->frames : 0.0);
  for (const auto& [cat, n] : r->frames_per_category) {
    std::printf("  %-9s %6lld frames, %lld videos, %lld instances\n", cat.c_str(),
                static_cast<long long>(n), static_cast<long long>(r->videos_per_category[cat]),
                static_cast<long long>(r->instances_per_category[cat]));
  }
  if (!r->dropped.empty()) {
    std::printf(
        "  %zu frame(s) left out (the loader could not use them; listed in the root attributes):\n",
        r->dropped.size());
    for (size_t i = 0; i < r->dropped.size() && i < 10; ++i)
      std::printf("    %s\n", r->dropped[i].c_str());
  }
  return 0;
}

StatusOr<std::array<double, 3>> ParseRatios(const std::string& s) {
  std::array<double, 3> r{};
  std::stringstream ss(s);
  std::string part;
  int i = 0;
  while (std::getline(ss, part, ',')) {
    if (i >= 3) break;
    try {
      r[i++] = std::stod(part);
    } catch (...) {
      i = -1;
      break;
    }
  }
  if (i != 3)
    return Status::InvalidArgument("--ratios: expected three numbers like 8,1,1, got \"" + s +
                                   "\"");
  return r;
}

int RunSplit(const std::string& dataset, const std::string& ratios_text, uint32_t seed,
             const std::string& method, const std::string& salt, const std::string& out) {
  StatusOr<std::array<double, 3>> ratios = ParseRatios(ratios_text);
  if (!ratios.ok()) {
    ReportError(ratios.status().message());
    return 2;
  }
  DatasetSplitOptions so;
  so.method = method;
  so.ratios = *ratios;
  so.seed = seed;
  so.salt = salt;
  StatusOr<nlohmann::json> split = SplitDataset(dataset, so);
  if (!split.ok()) return ReportError(split.status().message());
  const nlohmann::json& j = *split;
  const std::string text = j.dump(2) + "\n";
  if (out.empty()) {
    std::cout << text;
    return 0;
  }
  const Status st = WriteFileAtomic(out, text);
  if (!st.ok()) return ReportError(st.message());
  for (const auto& [cat, c] : j["categories"].items()) {
    std::printf("%s: train %zu, val %zu, test %zu instances\n", cat.c_str(), c["train"].size(),
                c["val"].size(), c["test"].size());
  }
  std::printf("-> %s\n", out.c_str());
  return 0;
}

int RunDatasetInspect(const std::string& dataset, bool check, bool json) {
  StatusOr<DatasetReport> r = InspectDataset(dataset, check);
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    std::cout << DatasetReportJson(*r).dump(2) << "\n";
    return check && !r->ok() ? 1 : 0;
  }
  for (const auto& [cat, c] : r->categories) {
    std::printf(
        "%-9s %6lld frames, %4lld videos, %4lld instances, points per frame %lld..%lld (mean "
        "%.0f)\n",
        cat.c_str(), static_cast<long long>(c.frames), static_cast<long long>(c.videos),
        static_cast<long long>(c.instances), static_cast<long long>(c.min_points),
        static_cast<long long>(c.max_points), c.mean_points);
    std::printf("%-9s NOCS: %s", "", c.nocs_shape.c_str());
    if (!c.nocs_extent.Empty()) {
      const Vec3d e = c.nocs_extent.Size();
      std::printf(", extent %.3f x %.3f x %.3f", e.x, e.y, e.z);
    }
    if (!c.volume_inside.empty()) {
      double lo = 1, hi = 0;
      for (const auto& [inst, f] : c.volume_inside) lo = std::min(lo, f), hi = std::max(hi, f);
      std::printf("; volumes %.2f-%.2f %% inside", 100 * lo, 100 * hi);
    }
    std::printf("\n");
    if (c.video_intersections.empty()) continue;
    int64_t videos_with_any = 0, most = 0;
    for (const auto& [video, t] : c.video_intersections) {
      videos_with_any += t.frames_with_any > 0;
      most = std::max(most, t.max_edges);
    }
    std::printf("%-9s self-intersection: %lld of %zu videos have intersecting edges (most %lld)\n",
                "", static_cast<long long>(videos_with_any), c.video_intersections.size(),
                static_cast<long long>(most));
  }
  if (check) {
    for (const std::string& w : r->warnings) std::printf("warning: %s\n", w.c_str());
    for (const std::string& p : r->problems) std::printf("%s\n", p.c_str());
    std::printf("%s: %s\n", dataset.c_str(),
                r->ok() ? "ok" : (std::to_string(r->problems.size()) + " problem(s)").c_str());
  }
  return check && !r->ok() ? 1 : 0;
}

int RunExportGltf(const std::string& recording, const std::string& out, const EpisodeGltfOptions& o,
                  bool json) {
  StatusOr<EpisodeGltfReport> r = ExportEpisodeGltf(recording, out, o);
  if (!r.ok()) return ReportError(r.status().message());
  if (json) {
    std::cout << nlohmann::json({{"out", out},
                                 {"frames", r->frames},
                                 {"vertices", r->vertices},
                                 {"hand_nodes", r->hand_nodes},
                                 {"duration_s", r->duration_s},
                                 {"bytes", r->bytes}})
                     .dump()
              << "\n";
  } else {
    std::printf(
        "%s -> %s: %lld frames over %.2f s as morph targets of %lld vertices, %lld hand "
        "joints, %.1f MB\n",
        recording.c_str(), out.c_str(), static_cast<long long>(r->frames), r->duration_s,
        static_cast<long long>(r->vertices), static_cast<long long>(r->hand_nodes),
        1e-6 * static_cast<double>(r->bytes));
  }
  return 0;
}

// `export gltf`.
void AddExportGltfCommand(CLI::App* exp, int* exit_code) {
  auto recording = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto o = std::make_shared<EpisodeGltfOptions>();
  auto no_hands = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  CLI::App* g = exp->add_subcommand(
      "gltf",
      "A recording as an animated glTF 2.0 binary that Blender, three.js and assimp play: the "
      "garment's frames as morph targets, the hands' joints as animated spheres (y-up, metres)");
  g->add_option("recording", *recording, "Recording (.vrgrec)")
      ->required()
      ->check(CLI::ExistingFile);
  g->add_option("--out,-o", *out, "glTF binary (.glb) to write")->required();
  g->add_option("--fps", o->fps, "Frames exported per second of recording")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 240.0));
  g->add_flag("--no-hands", *no_hands, "Leave the hands out");
  g->add_flag("--json", *json, "Machine-readable report");
  g->callback([=] {
    EpisodeGltfOptions options = *o;
    options.hands = !*no_hands;
    *exit_code = RunExportGltf(*recording, *out, options, *json);
  });
}

}  // namespace

void AddDatasetCommands(CLI::App* app, int* exit_code) {
  {
    CLI::App* exp = app->add_subcommand("export", "Export render stores to dataset layouts");
    exp->require_subcommand(1);
    auto stores = std::make_shared<std::vector<std::string>>();
    auto out = std::make_shared<std::string>();
    auto points = std::make_shared<int>(30000);
    auto seed = std::make_shared<uint64_t>(0);
    auto json = std::make_shared<bool>(false);
    CLI::App* vf = exp->add_subcommand(
        "vrfolding",
        "The VR-Folding layout GarmentTracking's loaders read: DATASET.zarr/<Category>/"
        "{samples, instances, summary}; written atomically (re-running replaces it)");
    vf->add_option("stores", *stores, "Render stores (zarr) from `vrgarment render`")
        ->required()
        ->check(CLI::ExistingDirectory);
    vf->add_option("--out,-o", *out, "Dataset (zarr v2 directory)")->required();
    vf->add_option("--points", *points, "Points per frame")
        ->capture_default_str()
        ->check(CLI::Range(1, 10000000));
    vf->add_option("--seed", *seed, "Seed of the point subsampling")->capture_default_str();
    vf->add_flag("--json", *json, "Machine-readable report");
    vf->callback([=] { *exit_code = RunExport(*stores, *out, *points, *seed, *json); });
    AddExportGltfCommand(exp, exit_code);
  }
  {
    auto dataset = std::make_shared<std::string>();
    auto ratios = std::make_shared<std::string>("8,1,1");
    auto seed = std::make_shared<uint32_t>(0);
    auto method = std::make_shared<std::string>("garmenttracking");
    auto salt = std::make_shared<std::string>("vrgarment");
    auto out = std::make_shared<std::string>();
    CLI::App* sp = app->add_subcommand(
        "split",
        "Train/val/test instance splits per category: GarmentTracking's exactly (numpy's "
        "RandomState(seed).permutation), or a stable hash split for growing datasets");
    sp->add_option("dataset", *dataset, "VR-Folding dataset (zarr)")
        ->required()
        ->check(CLI::ExistingDirectory);
    sp->add_option("--ratios", *ratios, "train,val,test")->capture_default_str();
    sp->add_option("--seed", *seed, "split_seed (garmenttracking)")->capture_default_str();
    sp->add_option("--method", *method, "garmenttracking or hash")
        ->capture_default_str()
        ->check(CLI::IsMember({"garmenttracking", "hash"}));
    sp->add_option("--salt", *salt, "Salt of the hash split")->capture_default_str();
    sp->add_option("--out,-o", *out, "splits.json (default: stdout)");
    sp->callback([=] { *exit_code = RunSplit(*dataset, *ratios, *seed, *method, *salt, *out); });
  }
  {
    CLI::App* ds = app->add_subcommand("dataset", "Inspect and validate exported datasets");
    ds->require_subcommand(1);
    for (const bool check : {false, true}) {
      auto dataset = std::make_shared<std::string>();
      auto json = std::make_shared<bool>(false);
      CLI::App* c = ds->add_subcommand(
          check ? "check" : "info", check ? "Check every frame against the layout and the loader's "
                                            "constraints (exit 1 on any problem)"
                                          : "Categories, instances, videos, frames, point counts");
      c->add_option("dataset", *dataset, "VR-Folding dataset (zarr)")->required();
      c->add_flag("--json", *json, "Machine-readable output");
      c->callback([=] { *exit_code = RunDatasetInspect(*dataset, check, *json); });
    }
  }
}

}  // namespace vrg
