// The `vrgarment` binary as a user runs it: exit codes, stderr messages, --help, --version,
// --json, and byte-identical outputs.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/file_util.h"

namespace vrg {
namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// This process's scratch folder (stdout and stderr of each run, a test's files), removed when the
// test program ends.
std::string Dir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/vrg_cli_test_" + std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(Dir(), ec);
  }
};
const ::testing::Environment* const kRemoveScratch =
    ::testing::AddGlobalTestEnvironment(new RemoveScratch);

// `env`: "NAME=VALUE ..." set for the command.
CliRun Vrg(const std::string& args, const std::string& env = "") {
  const std::string out = Dir() + "/stdout", err = Dir() + "/stderr";
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + "'" + VRG_BINARY + "' " + args +
                          " > '" + out + "' 2> '" + err + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFileToString(out).value();
  r.err = ReadFileToString(err).value();
  return r;
}

TEST(CliTest, VersionNamesGitAndLibraries) {
  const CliRun r = Vrg("--version");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"vrgarment ", "git ", "Bullet 3.", "Embree 3.", "OpenEXR 3.", "GCC"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " in " << r.out;
  }
}

TEST(CliTest, HelpOnEveryLevel) {
  for (const char* args : {"--help",
                           "garment --help",
                           "garment make --help",
                           "garment import --help",
                           "garment info --help",
                           "garment params --help",
                           "garment batch --help",
                           "simulate --help",
                           "bench --help",
                           "bench sim --help",
                           "record --help",
                           "replay --help",
                           "recording --help",
                           "recording info --help",
                           "recording check --help",
                           "recording recover --help",
                           "recording dump --help",
                           "export gltf --help",
                           "render --help",
                           "validate --help"}) {
    const CliRun r = Vrg(args);
    EXPECT_EQ(r.code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args << ": " << r.out;
  }
  EXPECT_NE(Vrg("--help").out.find("garment"), std::string::npos);
  EXPECT_NE(Vrg("garment make --help").out.find("--category"), std::string::npos);
}

TEST(CliTest, UsageErrorsExitTwoWithMessage) {
  CliRun r = Vrg("");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(r.err.empty());
  r = Vrg("garment make --category Tshirt");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = Vrg("garment make --category Shirt --out x.glb");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("Shirt"), std::string::npos) << r.err;
  r = Vrg("frobnicate");
  EXPECT_EQ(r.code, 2);
}

TEST(CliTest, MakeWritesGarmentAndInfoReportsIt) {
  const std::string path = Dir() + "/skirt.glb";
  CliRun r = Vrg("garment make --category Skirt --seed 5 --out '" + path + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto made = nlohmann::json::parse(r.out);
  r = Vrg("garment info '" + path + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  for (const char* key :
       {"category", "vertex_count", "triangle_count", "boundary_loops", "min_angle_deg", "nocs_min",
        "nocs_max", "canonical_box", "panels", "regions", "seed"}) {
    EXPECT_TRUE(info.contains(key)) << key;
  }
  EXPECT_EQ(info["category"], "Skirt");
  EXPECT_EQ(info["seed"], 5);
  EXPECT_EQ(info["boundary_loops"], 2);
  EXPECT_GE(info["min_angle_deg"].template get<double>(), 20.0);
  EXPECT_EQ(info["vertex_count"], made["vertex_count"]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(info["nocs_min"][k].template get<double>(), 0.0);
    EXPECT_LE(info["nocs_max"][k].template get<double>(), 1.0);
  }
  // Text mode names the essentials too.
  r = Vrg("garment info '" + path + "'");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("boundary loops  2 (expected 2)"), std::string::npos) << r.out;
}

// A made garment has a worn, three-dimensional canonical shape and a preview; a flat pattern
// taken as worn is caught by `garment info`'s collapsed-axis warning; inflating it on import
// gives it a worn shape.
TEST(CliTest, WornShapesPreviewsAndTheCollapsedAxisWarning) {
  const std::string glb = Dir() + "/worn_tee.glb", png = Dir() + "/worn_tee.png";
  CliRun r = Vrg("garment make -c Tshirt -s 2 -o '" + glb + "' --preview '" + png + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["nocs_shape"], "worn");
  EXPECT_GE(j["canonical_extent_m"][1].get<double>(), 0.10);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
  EXPECT_EQ(ReadFileToString(png).value().substr(1, 3), "PNG");

  const std::string as_worn = Dir() + "/flat_as_worn.glb";
  r = Vrg("garment import '" + glb +
          "' -c Tshirt --shape worn --canonical-box -1,-1,-1,1,1,1 -o '" + as_worn + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"];
  EXPECT_NE(j["warnings"][0].get<std::string>().find("along y, under 2 % of its largest"),
            std::string::npos);
  EXPECT_NE(r.err.find("vrgarment: warning: "), std::string::npos) << r.err;
  EXPECT_NE(Vrg("garment info '" + as_worn + "'").out.find("warning         the canonical shape"),
            std::string::npos);

  const std::string inflated = Dir() + "/inflated.glb";
  r = Vrg("garment import '" + glb + "' -c Tshirt --shape flat --body-half-depth 0.1 -o '" +
          inflated + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["nocs_shape"], "worn");
  EXPECT_GE(j["canonical_extent_m"][1].get<double>(), 0.10);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
}

// A garment round-tripped through another tool's OBJ (assimp) gets its front/back panels and
// regions back from the geometry and folds like the original; a single sheet has none, and
// folding refuses it with the reason instead of reporting a fold that never happened.
TEST(CliTest, ImportedGarmentsGetLabelsAndFoldOrAreRefused) {
  const std::string dir = Dir() + "/labels";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(Vrg("garment make -c Top -s 3 -n 800 -o '" + dir + "/top.glb'").code, 0);
  ASSERT_EQ(std::system(
                ("assimp export '" + dir + "/top.glb' '" + dir + "/top.obj' > /dev/null").c_str()),
            0);
  // assimp writes the glTF's y-up frame into the OBJ.
  CliRun r = Vrg("garment import '" + dir +
                 "/top.obj' -c Top --up y --shape flat --body-half-depth 0.1 -o '" + dir +
                 "/imported.glb' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["panels"].contains("unknown")) << j["panels"];
  EXPECT_GT(j["panels"]["front"].get<int>(), 300) << j["panels"];
  EXPECT_GT(j["panels"]["back"].get<int>(), 300) << j["panels"];
  EXPECT_EQ(j["regions"]["torso"], j["vertex_count"]) << j["regions"];
  r = Vrg("record --task folding -c Top --garment '" + dir + "/imported.glb' --out '" + dir +
          "/rec' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  ASSERT_EQ(j["episode_metrics"]["fold_pair_distance_cm"].size(), 2u) << j;
  for (const auto& d : j["episode_metrics"]["fold_pair_distance_cm"]) EXPECT_GT(d.get<double>(), 0);
  EXPECT_LT(j["episode_metrics"]["coverage_final"].get<double>(), 0.5) << j;

  // The front layer alone: no panels, a warning at import, a refusal when folding.
  const std::string sheet = dir + "/sheet.obj";
  std::ofstream(sheet) << "v 0 0 0\nv 0.2 0 0\nv 0.2 0 0.2\nv 0 0 0.2\nv 0.1 0 0.1\n"
                          "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n";
  r = Vrg("garment import '" + sheet + "' -c Skirt -o '" + dir + "/sheet.glb' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("no front/back panels"), std::string::npos) << r.err;
  r = Vrg("record --task folding -c Skirt --garment '" + dir + "/sheet.glb' --out '" + dir +
          "/rec_sheet'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("FAILED: folding needs the garment's front and back panels"),
            std::string::npos)
      << r.out;
  // A garment file of another category is named as such.
  r = Vrg("record --task folding -c Tshirt --garment '" + dir + "/imported.glb' --out '" + dir +
          "/rec_cat'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("a Top garment, not a Tshirt"), std::string::npos) << r.out;
}

// The OpenGL backend renders the same store format; a group keeps the backend it was made with.
TEST(CliTest, RenderWithTheGlBackendAndKeepItOnResume) {
  const std::string dir = Dir() + "/gl_backend";
  ASSERT_EQ(Vrg("record --task folding -c Skirt -s 3 -n 300 --out '" + dir + "'").code, 0);
  const std::string rec = dir + "/folding_Skirt_000003.vrgrec";
  CliRun r = Vrg("render '" + rec + "' --out '" + dir + "/gl.zarr' --backend gl --fps 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["frames_rendered"].get<int>(), 5);
  const nlohmann::json attrs = nlohmann::json::parse(
      ReadFileToString(dir + "/gl.zarr/folding_Skirt_000003/.zattrs").value());
  EXPECT_EQ(attrs["settings"]["backend"], "gl");
  EXPECT_TRUE(attrs["complete"].get<bool>());
  r = Vrg("render '" + rec + "' --out '" + dir + "/gl.zarr' --fps 2");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rendered with the gl backend, and this run uses embree; use --backend gl"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Vrg("render '" + rec + "' --out '" + dir + "/gl.zarr' --backend gl --fps 2").code, 0);
  EXPECT_NE(Vrg("--version").out.find("OpenGL backend: OSMesa: "), std::string::npos);
  // The cross-check on recordings of every category: `render compare` of both backends' stores
  // meets its thresholds for each recording.
  std::string recs = "'" + rec + "'";
  for (const char* category : {"Tshirt", "Trousers", "Top"}) {
    ASSERT_EQ(Vrg(std::string("record --task folding -c ") + category + " -s 3 -n 400 --out '" +
                  dir + "'")
                  .code,
              0);
    recs += " '" + dir + "/folding_" + category + "_000003.vrgrec'";
  }
  ASSERT_EQ(Vrg("render " + recs + " --out '" + dir + "/gl.zarr' --backend gl --fps 2").code, 0);
  ASSERT_EQ(Vrg("render " + recs + " --out '" + dir + "/embree.zarr' --fps 2").code, 0);
  r = Vrg("render compare '" + dir + "/gl.zarr' '" + dir + "/embree.zarr' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json c = nlohmann::json::parse(r.out);
  ASSERT_EQ(c["groups"].size(), 4u) << c;
  for (auto it = c["groups"].begin(); it != c["groups"].end(); ++it) {
    const nlohmann::json& g = it.value();
    EXPECT_GE(g["mask_agreement"].get<double>(), 0.995) << it.key();
    EXPECT_GE(g["depth_within_1mm"].get<double>(), 0.995) << it.key();
    EXPECT_LE(g["nocs_mean_difference"].get<double>(), 2e-3) << it.key();
    EXPECT_GE(g["rgb_psnr_db"].get<double>(), 30) << it.key();
    EXPECT_GT(g["compared_garment_pixels"].get<int>(), 10000) << it.key();
  }
  EXPECT_LT(c["rgb_psnr_db"].get<double>(), 99) << c;  // not the same bytes
  EXPECT_GT(c["views"].get<int>(), 80);
  r = Vrg("render compare '" + dir + "/embree.zarr' '" + dir + "/embree.zarr'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("all                              masks 100.0000 %"), std::string::npos)
      << r.out;
  r = Vrg("render compare '" + dir + "/embree.zarr' '" + dir + "/absent.zarr'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("absent.zarr: no such render store"), std::string::npos) << r.err;
}

TEST(CliTest, SameSeedSameBytes) {
  const std::string a = Dir() + "/a.glb", b = Dir() + "/b.glb", c = Dir() + "/c.glb";
  ASSERT_EQ(Vrg("garment make -c Top -s 9 -o '" + a + "'").code, 0);
  ASSERT_EQ(Vrg("garment make -c Top -s 9 -o '" + b + "'").code, 0);
  ASSERT_EQ(Vrg("garment make -c Top -s 10 -o '" + c + "'").code, 0);
  EXPECT_EQ(ReadFileToString(a).value(), ReadFileToString(b).value());
  EXPECT_NE(ReadFileToString(a).value(), ReadFileToString(c).value());
}

TEST(CliTest, SetOverridesAndRejectsBadParameters) {
  const std::string path = Dir() + "/tee.glb";
  CliRun r = Vrg("garment make -c Tshirt --set sleeve_length=0.2 --set half_width=0.25 -o '" +
                 path + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["params"]["sleeve_length"], 0.2);
  EXPECT_EQ(j["params"]["long_sleeve"], 0.0);
  r = Vrg("garment make -c Tshirt --set wingspan=2 -o '" + path + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("vrgarment: error: unknown Tshirt parameter 'wingspan'"), std::string::npos)
      << r.err;
  r = Vrg("garment make -c Tshirt --set half_width=0.9 -o '" + path + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("must be in [0.22, 0.3], got 0.9"), std::string::npos) << r.err;
}

TEST(CliTest, InfoAndImportErrorsNameTheFile) {
  CliRun r = Vrg("garment info '" + Dir() + "/absent.glb'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("absent.glb: no such file"), std::string::npos) << r.err;

  const std::string obj = Dir() + "/fin.obj";
  std::ofstream(obj) << "v 0 0 0\nv 0.2 0 0\nv 0.1 0 0.2\nv 0.1 0 -0.2\nv 0.1 0.2 0.1\n"
                        "f 1 2 3\nf 2 1 4\nf 1 2 5\n";
  r = Vrg("garment import '" + obj + "' --category Tshirt --out '" + Dir() + "/fin.glb'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("fin.obj: non-manifold mesh"), std::string::npos) << r.err;

  // A plain glTF is importable but is not a garment file for `info`.
  const std::string quad = Dir() + "/quad.obj";
  std::ofstream(quad) << "v 0 0 0\nv 0.3 0 0\nv 0.3 0 0.3\nv 0 0 0.3\nf 1 2 3 4\n";
  const std::string quad_glb = Dir() + "/quad.glb";
  r = Vrg("garment import '" + quad + "' -c Skirt --canonical-box -1,-1,-1,1,1,1 -o '" + quad_glb +
          "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["triangle_count"], 2);
  EXPECT_EQ(j["source"], "imported");
  EXPECT_EQ(j["canonical_box"]["max"][0], 1.0);
  EXPECT_EQ(Vrg("garment info '" + quad_glb + "'").code, 0);
}

TEST(CliTest, BatchMakesAndResumes) {
  const std::string dir = Dir() + "/batch";
  CliRun r = Vrg("garment batch -c Skirt -c Top --seeds 0:2 -n 500 --out-dir '" + dir + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["made"], 4);
  EXPECT_NE(r.err.find("4/4 garments"), std::string::npos) << "progress on stderr: " << r.err;
  r = Vrg("garment batch -c Skirt -c Top --seeds 0:3 -n 500 --out-dir '" + dir + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["made"], 2);
  EXPECT_EQ(j["skipped"], 4);
  r = Vrg("garment batch --seeds 3:1 --out-dir '" + dir + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--seeds '3:1': empty range"), std::string::npos) << r.err;
}

TEST(CliTest, SimulateReportsStatistics) {
  CliRun r = Vrg("simulate --category Skirt --scenario lift --vertices 600 --seconds 1.5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"settled_speed_mps", "below_table_nodes", "self_overlap_pairs",
                          "max_strain", "grasp_events", "nan_detected", "substep_ms_p50"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["grasp_events"], 1);
  EXPECT_EQ(j["nan_detected"], false);
  EXPECT_GT(j["lifted_height_m"].get<double>(), 0.2);
  r = Vrg("simulate --scenario drop --seconds 0.2 --vertices 500");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("settled speed"), std::string::npos) << r.out;
  r = Vrg("simulate --scenario spin");
  EXPECT_EQ(r.code, 2);
  r = Vrg("simulate --seconds -1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("ScenarioOptions.seconds"), std::string::npos) << r.err;
}

TEST(CliTest, FoldingEpisodeReportsMetricsAndPreview) {
  const std::string png = Dir() + "/sheet.png";
  CliRun r = Vrg("simulate --task folding -c Skirt -s 1 -n 600 --json --preview '" + png + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"coverage_final", "normalized_improvement", "fold_pair_distance_cm", "coverage_after_folds",
        "coverage_after_exact_folds", "sanity_ok", "sanity_flags", "wall_s", "sim_s",
        "substep_ms_p50", "substep_ms_p95", "bullet_ms_p50", "self_collision_ms_p50"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["fold_pair_distance_cm"].size(), 2u);
  // Timings are measured, not asserted; but every substep contains its parts, so each part's
  // median is at most the substep's (order statistics of pointwise smaller values).
  const double p50 = j["substep_ms_p50"].get<double>();
  EXPECT_GT(j["bullet_ms_p50"].get<double>(), 0.0);
  EXPECT_GT(j["self_collision_ms_p50"].get<double>(), 0.0);
  EXPECT_LE(j["bullet_ms_p50"].get<double>(), p50);
  EXPECT_LE(j["self_collision_ms_p50"].get<double>(), p50);
  EXPECT_LE(p50, j["substep_ms_p95"].get<double>());
  // Key frames: the start, then one after each fold, whose coverage is that fold's.
  ASSERT_EQ(j["key_frames"].size(), 3u);
  EXPECT_EQ(j["key_frames"][0]["name"], "start");
  EXPECT_EQ(j["key_frames"][0]["coverage"], j["coverage_start"]);
  EXPECT_EQ(j["key_frames"][2]["coverage"], j["coverage_after_folds"][1]);
  EXPECT_EQ(j["key_frames"][2]["coverage"], j["coverage_final"]);
  const std::string bytes = ReadFileToString(png).value();
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

TEST(CliTest, BenchSimReportsTheFigures) {
  const CliRun r = Vrg("bench sim --vertices 400 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"substep_ms_p50", "substep_ms_p95", "substep_ms_p50_no_selfcollision", "bullet_only_ms_p50",
        "bullet_step_ms_p50", "realtime_factor", "vertices"}) {
    ASSERT_TRUE(j.contains(key)) << key;
  }
  // Timings are benchmark figures, not test assertions: only check they were measured.
  EXPECT_GT(j["substep_ms_p50"].get<double>(), 0.0);
  EXPECT_GT(j["bullet_only_ms_p50"].get<double>(), 0.0);
}

TEST(CliTest, ParamsListsEveryCategory) {
  const CliRun r = Vrg("garment params --json");
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* c : {"Tshirt", "Trousers", "Top", "Skirt"}) {
    ASSERT_TRUE(j.contains(c)) << c;
    EXPECT_FALSE(j[c]["params"].empty());
  }
  EXPECT_NE(Vrg("garment params -c Skirt").out.find("flare"), std::string::npos);
}

TEST(CliTest, RecordInfoCheckRecoverDumpReplay) {
  const std::string out = Dir() + "/recordings";
  CliRun r =
      Vrg("record --task folding --category Skirt --instances 2 --seed 5 --vertices 300 "
          "--out '" +
          out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("[1/2] folding_Skirt_000005: recorded"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[2/2] folding_Skirt_000006: recorded"), std::string::npos) << r.out;
  const std::string file = out + "/folding_Skirt_000005.vrgrec";

  r = Vrg("recording info '" + file + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json info = nlohmann::json::parse(r.out);
  for (const char* k : {"format_version", "task", "category", "frames", "duration_s", "vertices",
                        "complete", "episode_metrics"}) {
    EXPECT_TRUE(info.contains(k)) << k;
  }
  EXPECT_EQ(info["format_version"], 1);
  EXPECT_EQ(info["task"], "folding");
  EXPECT_EQ(info["category"], "Skirt");
  EXPECT_TRUE(info["complete"].get<bool>());
  EXPECT_GT(info["frames"].get<int>(), 100);
  EXPECT_NEAR(info["duration_s"].get<double>(), (info["frames"].get<int>() - 1) / 25.0, 0.1);
  EXPECT_TRUE(info["episode_metrics"].contains("coverage_final"));
  // The exact self-intersection statistic over every frame; its last frame is the episode's end,
  // which the metrics counted too.
  const nlohmann::json& si = info["self_intersection"];
  EXPECT_EQ(si["frames"], info["frames"]);
  EXPECT_LE(si["frames_with_any"].get<int64_t>(), si["frames"].get<int64_t>());
  EXPECT_GE(si["max_intersecting_edges"].get<int64_t>(),
            si["final_intersecting_edges"].get<int64_t>());
  EXPECT_EQ(si["final_intersecting_edges"], info["episode_metrics"]["intersecting_edges"]);
  EXPECT_NE(Vrg("recording info '" + file + "'").out.find("self-intersection: "),
            std::string::npos);

  r = Vrg("recording check '" + file + "'");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(": ok,"), std::string::npos) << r.out;

  // Resume: a second run skips both.
  r = Vrg("record --task folding --category Skirt --instances 2 --seed 5 --vertices 300 --out '" +
          out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("folding_Skirt_000006: skipped"), std::string::npos) << r.out;
  // ... but not with other settings: those episodes fail, named, and the files stay as they were.
  const std::string before = ReadFileToString(file).value();
  r = Vrg("record --task folding --category Skirt --instances 2 --seed 5 --vertices 400 --out '" +
          out + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find(file + ": recorded with other settings (garment"), std::string::npos)
      << r.out;
  r =
      Vrg("record --task folding --category Skirt --instances 2 --seed 5 --vertices 300 --set "
          "position_iterations=5 --out '" +
          out + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("(sim.position_iterations: 10 in the file, 5 now)"), std::string::npos)
      << r.out;
  EXPECT_EQ(ReadFileToString(file).value(), before);

  // Damage a byte in the middle: check names the offset, recover salvages the rest.
  std::string bytes = ReadFileToString(file).value();
  const size_t at = bytes.size() / 2;
  bytes[at] ^= 0x40;
  const std::string bad = Dir() + "/damaged.vrgrec";
  std::ofstream(bad, std::ios::binary) << bytes;
  r = Vrg("recording check '" + bad + "' --json");
  EXPECT_EQ(r.code, 1);
  const nlohmann::json check = nlohmann::json::parse(r.out);
  ASSERT_FALSE(check["problems"].empty());
  const uint64_t offset = check["problems"][0]["offset"].get<uint64_t>();
  EXPECT_LE(offset, at);
  EXPECT_GT(offset + 30000, at);  // the damaged record starts shortly before the byte
  r = Vrg("recording check '" + bad + "'");
  // Problems go to stderr, each naming the file and the byte once.
  const std::string named = bad + ": byte " + std::to_string(offset) + ": ";
  EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(named + bad), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("byte " + std::to_string(offset) + ": byte"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("byte " + std::to_string(offset)), std::string::npos) << r.out;
  std::remove((Dir() + "/damaged.recovered.vrgrec").c_str());
  r = Vrg("recording recover '" + bad + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"].get<int>(), check["frames"].get<int>());
  EXPECT_EQ(Vrg("recording check '" + Dir() + "/damaged.recovered.vrgrec'").code, 0);
  r = Vrg("recording recover '" + bad + "'");  // never overwrites
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;

  // A damaged frame stops render with the offset; a cut-off recording renders the frames found,
  // and render says so, in words and JSON.
  r = Vrg("render '" + bad + "' --out '" + Dir() + "/damaged.zarr' --fps 2");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(bad + ": byte "), std::string::npos) << r.err;
  const std::string cut = Dir() + "/cut.vrgrec";
  std::ofstream(cut, std::ios::binary) << ReadFileToString(file).value().substr(0, at);
  const int found =
      nlohmann::json::parse(Vrg("recording check '" + cut + "' --json").out)["frames"];
  r = Vrg("render '" + cut + "' --out '" + Dir() + "/cut.zarr' --fps 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + cut + " was not closed cleanly (cut off"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("rendering the " + std::to_string(found) + " intact frames"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("(from a recording that was not closed cleanly)"), std::string::npos)
      << r.out;
  r = Vrg("render '" + cut + "' --out '" + Dir() + "/cut.zarr' --fps 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rendered = nlohmann::json::parse(r.out);
  EXPECT_FALSE(rendered["recording_complete"].get<bool>());
  EXPECT_EQ(rendered["recording_frames"].get<int>(), found);
  EXPECT_GT(rendered["bytes_per_frame"].get<double>(), 1e4);

  // Dump: one JSON line per frame.
  r = Vrg("recording dump '" + file + "' --no-vertices");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["index"], n++);
    EXPECT_FALSE(j["right_grip_vertex_id"].empty());
  }
  EXPECT_EQ(n, info["frames"].get<int>());

  r = Vrg("replay '" + file + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rep = nlohmann::json::parse(r.out);
  EXPECT_TRUE(rep["bit_identical"].get<bool>());
  EXPECT_EQ(rep["frames"], info["frames"]);
}

TEST(CliTest, RecordingErrorsNameFileAndOffset) {
  const std::string text = Dir() + "/notes.vrgrec";
  std::ofstream(text) << "just some notes";
  for (const char* cmd : {"recording info", "recording check", "recording dump", "replay"}) {
    const CliRun r = Vrg(std::string(cmd) + " '" + text + "'");
    EXPECT_EQ(r.code, 1) << cmd;
    EXPECT_NE(r.err.find("notes.vrgrec: byte 0: not a VR-Garment recording"), std::string::npos)
        << cmd << ": " << r.err;
  }
  CliRun r = Vrg("recording info '" + Dir() + "/nope.vrgrec'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nope.vrgrec: no such file"), std::string::npos) << r.err;
  r = Vrg("record --task ironing");
  EXPECT_EQ(r.code, 2);
  r = Vrg("record --pilot-id '../x' --out '" + Dir() + "/bad'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("pilot_id"), std::string::npos) << r.err;
}

TEST(CliTest, RenderWritesAStoreResumesAndNamesBadRigFields) {
  const std::string out = Dir() + "/render_rec";
  CliRun r =
      Vrg("record --task folding --category Top --seed 8 --vertices 300 --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rec = out + "/folding_Top_000008.vrgrec";
  const std::string store = Dir() + "/renders.zarr";
  std::system(("rm -rf '" + store + "'").c_str());
  r = Vrg("render '" + rec + "' --out '" + store + "' --fps 2 --points 4000 --json --preview '" +
          Dir() + "/render.png'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_GT(j["frames"].get<int>(), 5);
  EXPECT_EQ(j["frames_rendered"], j["frames"]);
  EXPECT_TRUE(ReadFileToString(Dir() + "/render.png").ok());
  EXPECT_TRUE(ReadFileToString(store + "/folding_Top_000008/.zattrs").ok());
  // Resume: nothing left to do.
  r = Vrg("render '" + rec + "' --out '" + store + "' --fps 2 --points 4000 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_EQ(j["frames_rendered"], 0);
  EXPECT_EQ(j["frames_skipped"], j["frames"]);
  // Other settings into the same store are refused.
  r = Vrg("render '" + rec + "' --out '" + store + "' --fps 3");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("other settings"), std::string::npos) << r.err;
  // A bad rig names the file and the field.
  const std::string rig = Dir() + "/bad_rig.json";
  std::ofstream(rig)
      << R"({"schema": "vrg.rig/1", "ring": {"views": 0, "distance_m": [1, 2], "pitch_deg": [40, 70], "intrinsics": {}}})";
  r = Vrg("render '" + rec + "' --out '" + Dir() + "/x.zarr' --rig '" + rig + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad_rig.json: field 'ring.views'"), std::string::npos) << r.err;
  EXPECT_EQ(Vrg("render").code, 2);
}

TEST(CliTest, BenchRenderReportsTheFigures) {
  const CliRun r = Vrg("bench render --frames 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* k : {"fps", "ceiling_fps", "ratio", "width", "height", "views", "threads"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_GT(j["fps"].get<double>(), 0);
  EXPECT_GT(j["ceiling_fps"].get<double>(), j["fps"].get<double>());
  EXPECT_EQ(j["views"], 4);
  EXPECT_EQ(j["width"], 640);
}

TEST(CliTest, DatasetCommandsNameBadInput) {
  const std::string empty = Dir() + "/not_a_dataset";
  std::system(("mkdir -p '" + empty + "'").c_str());
  CliRun r = Vrg("dataset info '" + empty + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not a VR-Folding dataset"), std::string::npos) << r.err;
  r = Vrg("export vrfolding '" + empty + "' --out '" + Dir() + "/ds.zarr'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no complete render groups"), std::string::npos) << r.err;
  r = Vrg("split '" + empty + "' --ratios 8,1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--ratios"), std::string::npos) << r.err;
}

// Under `ulimit -f` a write fails with "File too large" where it happens (the binary ignores
// SIGXFSZ): record reports it and keeps what it wrote recoverable, recover leaves no temporary
// file.
TEST(CliTest, AFileSizeLimitIsAnErrorNotADeath) {
  const std::string dir = Dir() + "/fsize";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  ASSERT_EQ(
      Vrg("record --task folding --category Top --seed 1 --vertices 300 --out '" + dir + "/rec'")
          .code,
      0);
  auto limited = [&](const std::string& args) {
    const std::string cmd = "ulimit -f 200; '" + std::string(VRG_BINARY) + "' " + args + " > '" +
                            dir + "/out' 2> '" + dir + "/err'";
    const int status = std::system(("sh -c \"" + cmd + "\"").c_str());
    return std::make_pair(WEXITSTATUS(status), ReadFileToString(dir + "/err").value());
  };
  auto [code, err] = limited("recording recover '" + dir +
                             "/rec/folding_Top_000001.vrgrec' --out '" + dir + "/copy.vrgrec'");
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find("copy.vrgrec.tmp: write failed: File too large"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/copy.vrgrec.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/copy.vrgrec"));
  std::tie(code, err) = limited(
      "record --task folding --category Top --seed 3 --vertices 300 --out '" + dir + "/big'");
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(ReadFileToString(dir + "/out").value().find("write failed: File too large"),
            std::string::npos);
  EXPECT_EQ(Vrg("recording recover '" + dir + "/big/folding_Top_000003.vrgrec' --out '" + dir +
                "/salvaged.vrgrec'")
                .code,
            0);
}

// A rig the schema allows but memory does not (one 16384 x 16384 view under a 6 GB address-space
// limit) is refused before anything is written; a recording that is refused leaves no store.
TEST(CliTest, RenderRefusesWhatCannotFitAndLeavesNoStoreBehind) {
  const std::string dir = Dir() + "/render_limits";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  ASSERT_EQ(
      Vrg("record --task folding --category Top --seed 1 --vertices 300 --out '" + dir + "/rec'")
          .code,
      0);
  std::ofstream(dir + "/huge.json") << nlohmann::json{{"schema", "vrg.rig/1"},
                                                      {"seed", 0},
                                                      {"ring",
                                                       {{"views", 1},
                                                        {"distance_m", {1.4, 1.6}},
                                                        {"pitch_deg", {40, 70}},
                                                        {"yaw_deg", {0, 360}},
                                                        {"target", "garment"},
                                                        {"intrinsics",
                                                         {{"fx", 9000},
                                                          {"fy", 9000},
                                                          {"cx", 8191.5},
                                                          {"cy", 8191.5},
                                                          {"width", 16384},
                                                          {"height", 16384},
                                                          {"near_m", 0.05},
                                                          {"far_m", 10.0}}}}}};
  const std::string cmd = "ulimit -v 6000000; '" + std::string(VRG_BINARY) + "' render '" + dir +
                          "/rec/folding_Top_000001.vrgrec' --rig '" + dir + "/huge.json' --out '" +
                          dir + "/huge.zarr' 2> '" + dir + "/err'";
  const int status = std::system(("sh -c \"" + cmd + "\"").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(ReadFileToString(dir + "/err")
                .value()
                .find("render: this rig needs about 12.3 GiB, more than "),
            std::string::npos)
      << ReadFileToString(dir + "/err").value();
  EXPECT_FALSE(std::filesystem::exists(dir + "/huge.zarr"));

  std::ofstream(dir + "/bad.vrgrec") << "not a recording";
  const CliRun r = Vrg("render '" + dir + "/bad.vrgrec' --out '" + dir + "/bad.zarr'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.vrgrec: byte 0: not a VR-Garment recording"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.zarr"));
}

// An episode whose garment file cannot be read fails with the reason and a well-formed name.
TEST(CliTest, AnUnreadableGarmentFailsItsEpisodeByName) {
  const std::string dir = Dir() + "/junk_garment";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  std::ofstream(dir + "/junk.glb") << "junk";
  const CliRun r = Vrg("record --task folding --category Tshirt --garment '" + dir +
                       "/junk.glb' --out '" + dir + "/rec'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("folding_Tshirt_unreadable_000000: FAILED: " + dir +
                       "/junk.glb: not a "
                       "readable glTF file"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("__"), std::string::npos) << r.out;
}

// Rewrites a JSON file in place.
void EditJson(const std::string& path, const std::function<void(nlohmann::json*)>& edit) {
  nlohmann::json j = nlohmann::json::parse(ReadFileToString(path).value());
  edit(&j);
  std::ofstream(path) << j.dump();
}

// Crafted render stores and datasets: names that would escape the output folder, shapes that
// would exhaust memory or run for hours, negative extents, zero chunks and unknown compressors.
// Each is refused with the file and the field, nothing is written outside the output, and
// validate and check agree.
TEST(CliTest, CraftedStoresAndDatasetsAreRefusedNamingTheFileAndField) {
  const std::string dir = Dir() + "/crafted";
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  ASSERT_EQ(
      Vrg("record --task folding --category Top --seed 2 --vertices 300 --out '" + dir + "/rec'")
          .code,
      0);
  const std::string store = dir + "/r.zarr", group = store + "/folding_Top_000002";
  ASSERT_EQ(
      Vrg("render '" + dir + "/rec/folding_Top_000002.vrgrec' --out '" + store + "' --fps 2").code,
      0);
  ASSERT_EQ(Vrg("export vrfolding '" + store + "' --out '" + dir + "/ds.zarr' --points 20000").code,
            0);
  auto crafted = [&](const std::string& name) {
    const std::string copy = dir + "/" + name;
    std::system(("rm -rf '" + copy + "' && cp -r '" + store + "' '" + copy + "'").c_str());
    return copy;
  };
  struct Case {
    std::string name, file;
    std::function<void(nlohmann::json*)> edit;
    std::string expected;
  };
  const std::vector<Case> stores = {
      {"traversal", ".zattrs",
       [](nlohmann::json* j) { (*j)["category"] = "../../../../pwn_category"; },
       ".zattrs: field 'category': \"../../../../pwn_category\" is not one of"},
      {"huge", "point_cloud/points/.zarray",
       [](nlohmann::json* j) { (*j)["shape"][0] = int64_t{1} << 40; },
       "point_cloud/points/.zarray: field 'shape'"},
      {"negative", "point_cloud/points/.zarray", [](nlohmann::json* j) { (*j)["shape"][0] = -5; },
       "point_cloud/points/.zarray: field 'shape[0]': -5 is not an extent"},
  };
  for (const Case& c : stores) {
    SCOPED_TRACE(c.name);
    const std::string copy = crafted(c.name);
    EditJson(copy + "/folding_Top_000002/" + c.file, c.edit);
    const CliRun r = Vrg("export vrfolding '" + copy + "' --out '" + dir + "/out_" + c.name + "'");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out_" + c.name));
  }
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(dir).parent_path().parent_path() /
                                       "pwn_category"));

  // A dataset sample's arrays: validate and check refuse the same crafted metadata.
  const std::string sample = [&] {
    for (const auto& e : std::filesystem::directory_iterator(dir + "/ds.zarr/Top/samples"))
      return e.path().string();
    return std::string();
  }();
  const std::vector<Case> datasets = {
      {"huge", "point_cloud/point/.zarray",
       [](nlohmann::json* j) { (*j)["shape"][0] = int64_t{1} << 40; }, "point_cloud/point"},
      {"negative", "point_cloud/point/.zarray", [](nlohmann::json* j) { (*j)["shape"][0] = -5; },
       "point_cloud/point"},
      {"zero_chunks", "point_cloud/nocs/.zarray", [](nlohmann::json* j) { (*j)["chunks"][0] = 0; },
       "point_cloud/nocs"},
      {"compressor", "point_cloud/rgb/.zarray",
       [](nlohmann::json* j) {
         (*j)["compressor"] = {{"id", "zstd"}};
       },
       "point_cloud/rgb"},
      {"short_nocs", "point_cloud/nocs/.zarray",
       [](nlohmann::json* j) {
         (*j)["shape"][0] = (*j)["shape"][0].get<int64_t>() - 1;
         (*j)["chunks"][0] = (*j)["shape"][0];
       },
       "point_cloud"},
  };
  for (const Case& c : datasets) {
    SCOPED_TRACE(c.name);
    const std::string copy = dir + "/ds_" + c.name + ".zarr";
    std::system(("rm -rf '" + copy + "' && cp -r '" + dir + "/ds.zarr' '" + copy + "'").c_str());
    const std::string s =
        copy + "/Top/samples/" + std::filesystem::path(sample).filename().string();
    EditJson(s + "/" + c.file, c.edit);
    CliRun r = Vrg("dataset check '" + copy + "'");
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << r.out;
    r = Vrg("validate '" + copy + "' --split all");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("vrgarment: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
}

// The whole chain on a small episode: record -> render -> export -> validate. The oracle scores
// zero (the data is consistent); noisier first-frame initialisation scores monotonically worse
// (at 10 fps; at 2 fps the kNN baseline loses track even from GT and the order is noise).
// A dataset mixing tasks is scored per category and per task (the paper's Table 1 rows): the
// per-task frames add up to the category's, and each task's D_corr is its own frames' mean.
TEST(CliTest, ValidateScoresEachTaskApart) {
  const std::string dir = Dir() + "/validate_tasks";
  std::system(("rm -rf '" + dir + "'").c_str());
  // Flattening seed 10: most 300-vertex Tops land flat, or are tidied flat without a grasp,
  // which leaves no grasp interval to score; this one is flung.
  for (const auto& [task, seed] : {std::pair{"folding", "2"}, {"flattening", "10"}}) {
    ASSERT_EQ(Vrg(std::string("record --task ") + task + " --category Top --seed " + seed +
                  " --vertices 300 --out '" + dir + "/rec'")
                  .code,
              0);
  }
  ASSERT_EQ(Vrg("render '" + dir + "/rec/folding_Top_000002.vrgrec' '" + dir +
                "/rec/flattening_Top_000010.vrgrec' --out '" + dir + "/r.zarr' --fps 2")
                .code,
            0);
  ASSERT_EQ(
      Vrg("export vrfolding '" + dir + "/r.zarr' --out '" + dir + "/ds.zarr' --points 20000").code,
      0);
  CliRun r =
      Vrg("validate '" + dir + "/ds.zarr' --split all --json --report '" + dir + "/report.md'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out);
  EXPECT_EQ(all["task"], "mixed");
  const nlohmann::json top = all["categories"]["Top"];
  ASSERT_TRUE(top["by_task"].contains("folding")) << top.dump();
  ASSERT_TRUE(top["by_task"].contains("flattening")) << top.dump();
  const nlohmann::json fold = top["by_task"]["folding"], flat = top["by_task"]["flattening"];
  EXPECT_EQ(fold["videos"], 1);
  EXPECT_EQ(flat["videos"], 1);
  const int64_t nf = fold["frames"].get<int64_t>(), nl = flat["frames"].get<int64_t>();
  EXPECT_GT(nf, 0);
  EXPECT_GT(nl, 0);
  EXPECT_EQ(nf + nl, top["frames"].get<int64_t>());
  // Pooled D_corr is the frame-weighted mean of the tasks'.
  EXPECT_NEAR(
      top["D_corr_cm"].get<double>(),
      (nf * fold["D_corr_cm"].get<double>() + nl * flat["D_corr_cm"].get<double>()) / (nf + nl),
      1e-9);
  for (const char* k : {"A3cm", "A5cm", "A8cm", "A10cm", "A15cm", "D_chamf_cm", "D_nocs"})
    EXPECT_TRUE(fold.contains(k)) << k;
  const std::string report = ReadFileToString(dir + "/report.md").value();
  EXPECT_NE(report.find("| flattening | Top |"), std::string::npos) << report;
  EXPECT_NE(report.find("| folding | Top |"), std::string::npos) << report;
}

TEST(CliTest, ValidateOracleIsZeroAndNoiseMakesItWorse) {
  const std::string dir = Dir() + "/validate";
  std::system(("rm -rf '" + dir + "'").c_str());
  // Long work reports progress on stderr; the last line of each ends "done".
  CliRun r =
      Vrg("record --task folding --category Top --seed 6 --vertices 300 --out '" + dir + "/rec'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("record folding Top: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" frames ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", done)"), std::string::npos) << r.err;
  r = Vrg("render '" + dir + "/rec/folding_Top_000006.vrgrec' --out '" + dir + "/r.zarr' --fps 10");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string last_line = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_NE(last_line.find("100% ("), std::string::npos) << r.err;
  EXPECT_NE(last_line.find(", done)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find(" MB on disk"), std::string::npos) << r.out;  // bytes per frame
  r = Vrg("export vrfolding '" + dir + "/r.zarr' --out '" + dir + "/ds.zarr' --points 20000");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(" MB per frame)"), std::string::npos) << r.out;
  // One instance: GarmentTracking's 8:1:1 split puts it in train, so the test split is empty.
  r = Vrg("validate '" + dir + "/ds.zarr' --tracker oracle");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("'test' split"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--split all"), std::string::npos) << r.err;
  EXPECT_EQ(Vrg("validate '" + dir + "/ds.zarr' --tracker oracle --allow-empty").code, 0);
  r = Vrg("validate '" + dir + "/ds.zarr' --split all --tracker oracle");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("validate oracle: 1/1 videos 100%"), std::string::npos) << r.err;
  r = Vrg("validate '" + dir + "/ds.zarr' --split all --tracker oracle --json");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out)["categories"]["Top"];
  EXPECT_GT(j["frames"].get<int>(), 5);
  EXPECT_EQ(j["D_corr_cm"].get<double>(), 0.0);
  EXPECT_EQ(j["D_chamf_cm"].get<double>(), 0.0);
  EXPECT_EQ(j["D_nocs"].get<double>(), 0.0);
  EXPECT_EQ(j["A3cm"].get<double>(), 1.0);
  // The data itself: points on the mesh (float16 storage: well under a millimetre), valid ids.
  EXPECT_LT(j["integrity"]["point_mesh_mm_mean"].get<double>(), 0.5);
  EXPECT_LT(j["integrity"]["point_mesh_mm_max"].get<double>(), 2.0);
  EXPECT_LT(j["integrity"]["nocs_error_mean"].get<double>(), 0.005);
  EXPECT_EQ(j["integrity"]["bad_grip_ids"].get<int>(), 0);
  // The largest init noise scores worse than GT init and than the smaller noises. Adjacent levels
  // may swap: on this 300-vertex Top the knn tracker's own failures dominate (docs/VALIDATION.md).
  std::map<std::string, double> d_corr;
  for (const char* init : {"gt", "noise1", "noise2", "noise3"}) {
    r = Vrg("validate '" + dir + "/ds.zarr' --split all --init " + init + " --json --report '" +
            dir + "/report_" + init + ".md' --plot '" + dir + "/plot.png'");
    ASSERT_EQ(r.code, 0) << r.err;
    j = nlohmann::json::parse(r.out)["categories"]["Top"];
    for (const char* k : {"A3cm", "A5cm", "A8cm", "A10cm", "A15cm", "D_corr_cm", "D_chamf_cm",
                          "D_nocs", "frames", "fps"}) {
      EXPECT_TRUE(j.contains(k)) << k;
    }
    d_corr[init] = j["D_corr_cm"].get<double>();
    EXPECT_TRUE(ReadFileToString(dir + "/report_" + init + ".md").ok());
    EXPECT_TRUE(ReadFileToString(dir + "/plot.png").ok());
  }
  for (const char* init : {"gt", "noise1", "noise2"}) {
    EXPECT_GT(d_corr["noise3"], d_corr[init]) << init;
  }
  // Predictions in GarmentTracking's layout, scored back through --model-cmd (an "external model"
  // that copies them): the same metrics as in-process.
  r = Vrg("validate '" + dir + "/ds.zarr' --split all --json --predictions-out '" + dir + "/pred'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json in_process = nlohmann::json::parse(r.out)["categories"]["Top"];
  EXPECT_TRUE(ReadFileToString(dir + "/pred/Top/config.yaml").ok());
  EXPECT_TRUE(ReadFileToString(dir + "/pred/Top/prediction.zarr/.zattrs").ok());
  // Without --predictions-out the model writes into a temporary folder, removed afterwards.
  r = Vrg("validate '" + dir + "/ds.zarr' --split all --json --model-cmd 'cp -r \"" + dir +
          "/pred/Top\" \"$VRG_PREDICTION_DIR/\" && echo \"$VRG_PREDICTION_DIR\" > \"" + dir +
          "/model_dir\"'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string model_dir = ReadFileToString(dir + "/model_dir").value();
  model_dir = model_dir.substr(0, model_dir.find('\n'));
  EXPECT_NE(model_dir.find("vrg_predictions_"), std::string::npos) << model_dir;
  EXPECT_FALSE(std::filesystem::exists(model_dir)) << model_dir;
  const nlohmann::json external = nlohmann::json::parse(r.out)["categories"]["Top"];
  EXPECT_EQ(external["frames"], in_process["frames"]);
  EXPECT_NEAR(external["D_corr_cm"].get<double>(), in_process["D_corr_cm"].get<double>(), 1e-9);
  EXPECT_NEAR(external["D_chamf_cm"].get<double>(), in_process["D_chamf_cm"].get<double>(), 1e-9);
  EXPECT_NEAR(external["D_nocs"].get<double>(), in_process["D_nocs"].get<double>(), 1e-9);
  EXPECT_EQ(external["A5cm"], in_process["A5cm"]);
  r = Vrg("validate '" + dir +
          "/ds.zarr' --split all --model-cmd 'echo \"$VRG_PREDICTION_DIR\" > \"" + dir +
          "/model_dir\"; false'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--model-cmd exited"), std::string::npos) << r.err;
  model_dir = ReadFileToString(dir + "/model_dir").value();
  model_dir = model_dir.substr(0, model_dir.find('\n'));
  EXPECT_FALSE(model_dir.empty());
  EXPECT_FALSE(std::filesystem::exists(model_dir)) << model_dir;
}

// `got` against `want`, recursively: the same keys and strings, numbers within 1e-9 relative.
void ExpectSameJson(const nlohmann::json& got, const nlohmann::json& want, const std::string& at) {
  if (want.is_number() && got.is_number()) {
    const double a = got.get<double>(), b = want.get<double>();
    EXPECT_LE(std::abs(a - b), 1e-9 * std::max(1.0, std::abs(b))) << at << ": " << a << " vs " << b;
    return;
  }
  ASSERT_EQ(got.type(), want.type()) << at;
  if (want.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      ASSERT_TRUE(got.contains(it.key())) << at << "." << it.key() << " missing";
      ExpectSameJson(got[it.key()], it.value(), at + "." + it.key());
    }
    EXPECT_EQ(got.size(), want.size()) << at << ": keys added";
  } else if (want.is_array()) {
    ASSERT_EQ(got.size(), want.size()) << at;
    for (size_t i = 0; i < want.size(); ++i)
      ExpectSameJson(got[i], want[i], at + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(got, want) << at;
  }
}

// The driver-side summaries of the public captures against golden outputs in tests/data/golden/
// (every field: counts, rates, gaps, ranges, configuration). A deliberate change regenerates them:
// VRG_UPDATE_GOLDEN=1 build/tests/cli_test --gtest_filter='*Golden*', then review the diff.
TEST(CliTest, DevicesReplayMatchesTheGoldenSummaries) {
  for (const char* capture : {"vive_cal", "tracker-gen2-wired-buttons"}) {
    const CliRun r = Vrg(std::string("devices replay --json --pcap '") + VRG_CAPTURES + "/" +
                         capture + ".pcap.gz'");
    ASSERT_EQ(r.code, 0) << r.err;
    nlohmann::json got = nlohmann::json::parse(r.out);
    got.erase("file");
    const std::string golden = std::string(VRG_GOLDEN) + "/devices-replay-" + capture + ".json";
    if (std::getenv("VRG_UPDATE_GOLDEN")) {
      std::ofstream(golden) << got.dump(2) << "\n";
      continue;
    }
    const StatusOr<std::string> want = ReadFileToString(golden);
    ASSERT_TRUE(want.ok()) << want.status().message();
    ExpectSameJson(got, nlohmann::json::parse(*want), capture);
  }
}

TEST(CliTest, DevicesPcapSummarisesACapture) {
  CliRun r = Vrg(std::string("devices pcap '") + VRG_CAPTURES + "/vive_cal.pcap.gz' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["link_type"], 220);
  bool found = false;
  for (const auto& s : j["streams"]) {
    if (s["device"] == 62 && s["endpoint"] == 0x81) {
      found = true;
      EXPECT_EQ(s["report_ids"]["32"], 20569);
      EXPECT_NEAR(s["vive_imu"]["rate_hz"].get<double>(), 1000, 30);
    }
  }
  EXPECT_TRUE(found);
  // Devices: none through hidapi on a machine without them; a capture's as the drivers see them.
  r = Vrg("devices list --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(r.out)["backend"].get<std::string>().find("hidapi"),
            std::string::npos);
  r = Vrg(std::string("devices list --json --capture '") + VRG_CAPTURES + "/vive_cal.pcap.gz'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json listed = nlohmann::json::parse(r.out);
  ASSERT_EQ(listed["devices"].size(), 3u);
  EXPECT_EQ(listed["devices"][1]["id"], "28de:2000");
  // Raw capture through the driver and bit-exact replay of the log.
  const std::string raw = Dir() + "/hmd.vrgraw";
  std::remove(raw.c_str());
  r = Vrg(std::string("devices capture --json --from-pcap '") + VRG_CAPTURES +
          "/vive_cal.pcap.gz' --out '" + raw + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json captured = nlohmann::json::parse(r.out)["devices"];
  r = Vrg("devices replay --json --raw '" + raw + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json replayed = nlohmann::json::parse(r.out)["devices"];
  ASSERT_EQ(captured.size(), 2u);
  ASSERT_EQ(replayed.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    for (const char* k : {"model_number", "imu_reports", "imu_samples", "sample_rate_hz",
                          "accel_rest_mps2_median", "config_json_bytes"}) {
      EXPECT_EQ(captured[i][k], replayed[i][k]) << k;
    }
  }
  EXPECT_EQ(replayed[1]["imu_samples"], 22075);
  r = Vrg("devices capture --out '" + raw + "' --seconds 0.2");
  EXPECT_EQ(r.code, 1) << "no devices on this machine, or the file exists";
  // The driver-side summary: configuration and IMU per device.
  r = Vrg(std::string("devices replay --pcap '") + VRG_CAPTURES +
          "/tracker-gen2-wired-buttons.pcap.gz' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rep = nlohmann::json::parse(r.out);
  ASSERT_EQ(rep["devices"].size(), 1u);
  const nlohmann::json& t = rep["devices"][0];
  for (const char* k :
       {"imu_reports", "imu_samples", "sample_rate_hz", "sequence_gaps", "accel_rest_mps2_median",
        "accel_range_g", "config_json_bytes", "model_number"}) {
    EXPECT_TRUE(t.contains(k)) << k;
  }
  EXPECT_EQ(t["model_number"], "VIVE Tracker Pro MV");
  EXPECT_EQ(t["config_json_bytes"], 8735);
  EXPECT_NEAR(t["accel_rest_mps2_median"].get<double>(), 9.81, 0.3);
  const std::string junk = Dir() + "/junk.pcap";
  std::ofstream(junk) << "not a capture at all, just text";
  r = Vrg("devices pcap '" + junk + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("junk.pcap: byte 0"), std::string::npos) << r.err;
}

// A UDP port on 127.0.0.1 that is free now: the kernel picks it for a socket bound to port 0. Tests
// run in parallel (ctest -j), so a port derived from the process id could collide with another
// test's (it did: one test's sender fed another's listener).
std::string FreeUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  close(fd);
  return std::to_string(ntohs(a.sin_port));
}

TEST(CliTest, BridgeSendReplaysARecordingToBridgeListen) {
  const std::string out = Dir() + "/bridge";
  CliRun r =
      Vrg("record --task folding --category Skirt --seed 1 --vertices 300 --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string port = FreeUdpPort();
  const std::string listen_json = Dir() + "/listen.json";
  // The listener runs in the background for 4 s; the sender starts after 0.5 s at 10x speed.
  const std::string cmd = std::string("'") + VRG_BINARY +
                          "' devices bridge-listen --on udp://127.0.0.1:" + port +
                          " --seconds 4 --json > '" + listen_json + "' & sleep 0.5; '" +
                          VRG_BINARY + "' devices bridge-send '" + out +
                          "/folding_Skirt_000001.vrgrec' --to udp://127.0.0.1:" + port +
                          " --speed 10 --json > '" + Dir() + "/send.json'; wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const nlohmann::json sent = nlohmann::json::parse(ReadFileToString(Dir() + "/send.json").value());
  const nlohmann::json got = nlohmann::json::parse(ReadFileToString(listen_json).value());
  const int64_t packets = sent["hand_packets"].get<int64_t>() + sent["pose_packets"].get<int64_t>();
  EXPECT_GT(sent["hand_packets"].get<int64_t>(), 500);
  // Loopback may drop a datagram when the sender outruns the socket buffer on a busy machine; what
  // arrived must be accounted for exactly.
  EXPECT_GE(got["datagrams"].get<int64_t>(), packets * 95 / 100);
  EXPECT_EQ(got["garbage"], 0);
  EXPECT_EQ(got["duplicates"], 0);
  EXPECT_EQ(got["accepted"].get<int64_t>() + got["ring_overflow"].get<int64_t>(),
            got["datagrams"].get<int64_t>());
  ASSERT_EQ(got["streams"].size(), 3u);
  EXPECT_EQ(got["streams"][0]["role"], "headset");
  EXPECT_EQ(got["streams"][1]["role"], "left_hand");
  EXPECT_EQ(got["streams"][2]["role"], "right_hand");
  r = Vrg("devices bridge-send '" + out + "/folding_Skirt_000001.vrgrec' --to udp://nowhere:1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'nowhere' is not an IPv4 address"), std::string::npos) << r.err;
}

// Records a scripted Skirt fold into OUT/scripted, then a live session of the same garment into
// OUT/live with `input` (a pilot address ending in :PORT, appended here) and `record_flags`,
// while the reference sender (with `send_flags`) streams the scripted episode's hands to it over
// loopback. The live command's output goes to OUT/live.txt. Returns the live recording's path.
std::string RecordLiveFromScripted(const std::string& out, const std::string& input,
                                   const std::string& record_flags, const std::string& send_flags) {
  CliRun r = Vrg("record --task folding --category Skirt --seed 1 --vertices 600 --out '" + out +
                 "/scripted'");
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string port = FreeUdpPort();
  const std::string cmd =
      std::string("'") + VRG_BINARY +
      "' record --task folding --category Skirt --seed 1 --vertices 600 --wait 20 --out '" + out +
      "/live' --input " + input + port + " " + record_flags + " > '" + out +
      "/live.txt' 2>&1 & sleep 0.5; '" + VRG_BINARY + "' devices bridge-send " + send_flags + " '" +
      out + "/scripted/folding_Skirt_000001.vrgrec' --to udp://127.0.0.1:" + port +
      " > /dev/null; wait";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return out + "/live/folding_Skirt_000001.vrgrec";
}

// The grasp events of a recording, in order, as "left:41" (hand:vertex).
std::vector<std::string> Grasps(const std::string& recording) {
  const CliRun r = Vrg("recording dump --no-vertices '" + recording + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<std::string> grasps;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json frame = nlohmann::json::parse(line);
    for (const nlohmann::json& e : frame["events"]) {
      if (e["type"] == "grasp") {
        grasps.push_back(e["hand"].get<std::string>() + ":" +
                         std::to_string(e["vertex"].get<int>()));
      }
    }
  }
  return grasps;
}

// Final coverage below which a live recording of the 600-vertex Skirt's folding episode counts as
// folded (flat is 1.0). Open loop, the streamed hands meet a cloth that lies a little off the
// volunteer's, and mesh resolution decides how well the folds land then. At 300 vertices
// (3.5 cm edges) every second fold drags the stack (pair distances 12-20 cm at seeds 0-7), and,
// the hands aiming at the grasp points' own partners, which slide with their layer, this seed's
// scripted second fold spreads the garment out again (0.92). At 600 the scripted episode ends at
// 0.30.
constexpr double kFoldedCoverage = 0.85;

// A live recording of the scripted episode's hands, streamed open loop: the first fold grasps with
// both hands, as the volunteer did (near, not always at, its vertices: a glove's fitted thumb is
// up to 3 mm off, and the patch starts at the node nearest the pinch). After it the cloth lies
// near, not exactly on, the volunteer's: how the datagrams fell on substeps differs from run to
// run (a loaded machine; a sender that stalled delivers its samples late, all at once), and
// cloth amplifies it, so a pinch of the second fold, aimed where the volunteer's cloth was, may
// close a few cm above this one. So: at least one hand grasps in the second fold too.
void ExpectTheFoldsOf(const std::string& scripted, const std::string& live) {
  const std::vector<std::string> want = Grasps(scripted), got = Grasps(live);
  ASSERT_EQ(want.size(), 4u) << "the scripted volunteer: both hands, both folds";
  ASSERT_GE(got.size(), 3u);
  auto hands_of_first_fold = [](const std::vector<std::string>& g) {
    std::vector<std::string> hands = {g[0].substr(0, g[0].find(':')),
                                      g[1].substr(0, g[1].find(':'))};
    std::sort(hands.begin(), hands.end());
    return hands;
  };
  EXPECT_EQ(hands_of_first_fold(got), hands_of_first_fold(want)) << got[0] << " " << got[1];
}

// Records the live test episode twice from the raw log `raw` (`--input replay:`, into OUT/replay_a
// and OUT/replay_b, the wall-clock start fixed), expects the two recordings bit-identical and
// returns the first's path.
std::string ReplayTwiceBitIdentically(const std::string& raw, const std::string& out) {
  for (const char* name : {"replay_a", "replay_b"}) {
    const CliRun r = Vrg(
        "record --task folding --category Skirt --seed 1 --vertices 600 --input 'replay:" + raw +
            "' --out '" + out + "/" + name + "'",
        "SOURCE_DATE_EPOCH=1700000000");
    EXPECT_EQ(r.code, 0) << r.err;
  }
  const std::string replayed = out + "/replay_a/folding_Skirt_000001.vrgrec";
  const StatusOr<std::string> a = ReadFileToString(replayed),
                              b = ReadFileToString(out + "/replay_b/folding_Skirt_000001.vrgrec");
  EXPECT_TRUE(a.ok() && b.ok() && *a == *b) << "two replays of one log are bit-identical";
  return replayed;
}

// `recording dump` of a recording, one JSON object per frame.
std::vector<nlohmann::json> DumpFrames(const std::string& recording) {
  const CliRun r = Vrg("recording dump '" + recording + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<nlohmann::json> frames;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) frames.push_back(nlohmann::json::parse(line));
  return frames;
}

TEST(CliTest, LiveRecordingFromGlovesAndWristTrackersGraspsAndFolds) {
  // The same episode streamed as a glove + wrist-tracker rig would send it: per hand a wrist
  // pose stream and a glove of 15 finger bones; the recorder composes the 26 joints.
  const std::string out = Dir() + "/gloves";
  const std::string live =
      RecordLiveFromScripted(out, "bridge:udp://127.0.0.1:", "", "--gloves --no-headset");
  CliRun r = Vrg("recording info '" + live + "' --json");
  ASSERT_EQ(r.code, 0) << r.err << ReadFileToString(out + "/live.txt").value();
  const nlohmann::json m = nlohmann::json::parse(r.out)["episode_metrics"];
  EXPECT_LT(m["coverage_final"].get<double>(), kFoldedCoverage) << "the gloved hands folded it";
  EXPECT_TRUE(m["sanity_ok"].get<bool>());
  ExpectTheFoldsOf(out + "/scripted/folding_Skirt_000001.vrgrec", live);
  r = Vrg("devices replay --raw '" + out + "/live/session.vrgraw' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json bridge = nlohmann::json::parse(r.out)["bridge"];
  EXPECT_GT(bridge["glove_messages"].get<int64_t>(), 1000);
  EXPECT_EQ(bridge["hand_messages"], 0);
  EXPECT_EQ(bridge["garbage"], 0);
}

TEST(CliTest, LiveRecordingFromTheBridgeGraspsAndFoldsLikeTheScriptedOne) {
  // End to end over loopback: the reference sender streams a scripted episode's hands in real
  // time; `record --input bridge:` simulates the same garment with them and records.
  const std::string out = Dir() + "/live";
  const std::string live = RecordLiveFromScripted(out, "bridge:udp://127.0.0.1:", "--json", "");
  CliRun r = Vrg("recording info '" + live + "' --json");
  ASSERT_EQ(r.code, 0) << r.err << ReadFileToString(out + "/live.txt").value();
  const nlohmann::json info = nlohmann::json::parse(r.out);
  EXPECT_TRUE(info["complete"].get<bool>());
  EXPECT_EQ(info["input_source"], "bridge");
  const nlohmann::json m = info["episode_metrics"];
  EXPECT_GT(m["coverage_start"].get<double>(), 0.95);
  EXPECT_LT(m["coverage_final"].get<double>(), kFoldedCoverage) << "the streamed hands folded it";
  EXPECT_TRUE(m["sanity_ok"].get<bool>());
  EXPECT_GE(m["max_lag_ms"].get<double>(), 0) << "how far the simulator fell behind the clock";
  ExpectTheFoldsOf(out + "/scripted/folding_Skirt_000001.vrgrec", live);
  // The headset came over the bridge too: frames while it streamed carry its pose; the last one,
  // after a second of silence, marks it invalid (stale).
  const std::vector<nlohmann::json> frames = DumpFrames(live);
  ASSERT_GT(frames.size(), 100u);
  EXPECT_TRUE(frames[100]["headset"]["valid"].get<bool>());
  EXPECT_NEAR(frames[100]["headset"]["p"][1].get<double>(), 1.619, 0.01) << "the pilot's eyes";
  EXPECT_FALSE(frames.back()["headset"]["valid"].get<bool>());
  // The sender streams held hands too: the scripted episode's 0.6 s holds are no gaps (a gap of
  // a few hundred ms could be a loaded machine stalling the sender; none is this long).
  for (const nlohmann::json& f : frames) {
    for (const nlohmann::json& e : f["events"]) {
      if (e["type"] != "device_gap") continue;
      EXPECT_LT(e["duration_ns"].get<int64_t>(), 500'000'000) << e;
    }
  }
  // The session log has the receiver's counters with each episode.
  std::istringstream session(ReadFileToString(out + "/live/session.jsonl").value());
  bool counted = false;
  for (std::string line; std::getline(session, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["event"] != "episode") continue;
    counted = true;
    EXPECT_GT(j["input_stats"]["bridge"]["datagrams"].get<int64_t>(), 1000) << line;
    EXPECT_EQ(j["input_stats"]["bridge"]["garbage"], 0) << line;
    EXPECT_EQ(j["input_stats"]["bridge"]["ring_overflow"], 0) << line;
  }
  EXPECT_TRUE(counted);

  // Every datagram went to the session's raw log; replaying it through the same parsers (on a fake
  // clock, faster than real time) folds the garment again, and two replays are bit-identical.
  const std::string raw = out + "/live/session.vrgraw";
  r = Vrg("devices replay --raw '" + raw + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json raw_summary = nlohmann::json::parse(r.out);
  EXPECT_GT(raw_summary["bridge"]["hand_messages"].get<int64_t>(), 1000) << r.out;
  EXPECT_EQ(raw_summary["bridge"]["garbage"], 0);
  EXPECT_EQ(raw_summary["records"], raw_summary["bridge"]["datagrams"]);
  const std::string replayed = ReplayTwiceBitIdentically(raw, out);
  r = Vrg("recording info '" + replayed + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json again = nlohmann::json::parse(r.out);
  EXPECT_TRUE(again["complete"].get<bool>());
  EXPECT_EQ(again["input_source"], "replay");
  EXPECT_LT(again["episode_metrics"]["coverage_final"].get<double>(), kFoldedCoverage);
  ExpectTheFoldsOf(out + "/scripted/folding_Skirt_000001.vrgrec", replayed);
  r = Vrg("record --input 'replay:" + out + "/live.txt' --out '" + out + "/bad'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("live.txt"), std::string::npos) << r.err;

  r = Vrg("record --input bridge:udp://127.0.0.1 --out '" + out + "/bad'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("SessionOptions.pilot"), std::string::npos) << r.err;
}

TEST(CliTest, LiveRecordingWithTheHeadsetFromTheViveImu) {
  // vive+bridge: the hands over the bridge (no headset stream), the headset's orientation from the
  // Vive HMD of the public capture served as a HID device; both go to the session's raw log.
  const std::string out = Dir() + "/vive";
  const std::string live = RecordLiveFromScripted(
      out, "vive+bridge:udp://127.0.0.1:",
      std::string("--hid-capture '") + VRG_CAPTURES + "/vive_cal.pcap.gz'", "--no-headset");
  CliRun r = Vrg("recording info '" + live + "' --json");
  ASSERT_EQ(r.code, 0) << r.err << ReadFileToString(out + "/live.txt").value();
  const nlohmann::json info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["input_source"], "devices");
  EXPECT_LT(info["episode_metrics"]["coverage_final"].get<double>(), kFoldedCoverage);
  const std::vector<nlohmann::json> frames = DumpFrames(live);
  ASSERT_GT(frames.size(), 100u);
  // 3-DoF: the orientation comes from the IMU, the position is the fixed eye of the scripted pilot.
  const nlohmann::json& head = frames[100]["headset"];
  EXPECT_TRUE(head["valid"].get<bool>());
  EXPECT_NEAR(head["p"][1].get<double>(), 1.619, 0.01);
  // The raw log holds the IMU's reports and the bridge's datagrams; both replay.
  r = Vrg("devices replay --raw '" + out + "/live/session.vrgraw' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json raw = nlohmann::json::parse(r.out);
  ASSERT_EQ(raw["devices"].size(), 1u) << r.out;
  EXPECT_EQ(raw["devices"][0]["model_number"], "Vive MV");
  EXPECT_EQ(raw["devices"][0]["imu_reports"], 20569);
  EXPECT_GT(raw["bridge"]["hand_messages"].get<int64_t>(), 1000);
  EXPECT_EQ(raw["bridge"]["pose_messages"], 0) << "--no-headset";
  // The headset's lightcap interface (report 0x25 on EP 0x82) is logged raw, as stream 2.
  bool lightcap = false;
  for (const nlohmann::json& s : raw["streams"]) {
    if (s["stream"] == 2) {
      lightcap = true;
      EXPECT_EQ(s["input_reports"], 16311) << s;
    }
  }
  EXPECT_TRUE(lightcap) << r.out;

  // `--input replay:` replays the IMU too (each report once the replay reaches the time it was
  // read, through the same driver): the headset turns as it did live, and two replays of the log
  // are bit-identical.
  const std::string replayed = ReplayTwiceBitIdentically(out + "/live/session.vrgraw", out);
  const std::vector<nlohmann::json> again = DumpFrames(replayed);
  ASSERT_GT(again.size(), 100u);
  for (size_t i : {size_t{50}, size_t{100}, again.size() / 2}) {
    ASSERT_TRUE(again[i]["headset"]["valid"].get<bool>()) << i;
    const nlohmann::json &a = again[i]["headset"]["q"], &b = frames[i]["headset"]["q"];
    double dot = 0;
    for (int k = 0; k < 4; ++k) dot += a[k].get<double>() * b[k].get<double>();
    EXPECT_GT(std::abs(dot), std::cos(0.5 * 2.0 * M_PI / 180)) << "within 2 degrees, frame " << i;
  }
}

}  // namespace
}  // namespace vrg
