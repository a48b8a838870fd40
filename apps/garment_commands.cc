// `vrgarment garment make|import|info|params`.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/commands.h"
#include "sim/garment/canonical_box.h"
#include "sim/garment/garment_batch.h"
#include "sim/garment/garment_generator.h"
#include "sim/garment/garment_gltf.h"
#include "sim/garment/garment_import.h"
#include "sim/garment/garment_params.h"
#include "sim/garment/garment_preview.h"
#include "sim/garment/garment_summary.h"

namespace vrg {
namespace {

std::vector<std::string> CategoryNames() {
  std::vector<std::string> names;
  for (Category c : AllCategories()) names.push_back(CategoryName(c));
  return names;
}

// Writes the preview when asked for; false (with the error reported) when that fails.
bool WritePreviewIfAsked(const GarmentAsset& g, const std::string& preview) {
  if (preview.empty()) return true;
  const Status st = WriteGarmentPreview(preview, g);
  if (!st.ok()) ReportError(st.message());
  return st.ok();
}

void PrintSummary(const GarmentAsset& g, const std::string& path, bool json) {
  const GarmentSummary s = SummarizeGarment(g, path);
  if (json) {
    std::cout << GarmentSummaryJson(s).dump(2) << "\n";
    for (const std::string& w : s.warnings)
      std::cerr << "vrgarment: warning: " << path << ": " << w << "\n";
  } else {
    std::cout << GarmentSummaryText(s);
  }
}

struct MakeArgs {
  std::string category;
  uint64_t seed = 0;
  int vertices = GarmentOptions().target_vertices;
  double layer_gap = GarmentOptions().layer_gap_m;
  std::vector<std::string> sets;
  std::string out;
  std::string preview;
  bool json = false;
};

int RunGarmentMake(const MakeArgs& a) {
  GarmentOptions options;
  options.category = *ParseCategory(a.category);
  options.seed = a.seed;
  options.target_vertices = a.vertices;
  options.layer_gap_m = a.layer_gap;
  for (const std::string& s : a.sets) {
    const Status st = ParseParamAssignment(s, &options.overrides);
    if (!st.ok()) return ReportError(st.message());
  }
  StatusOr<GarmentAsset> g = MakeProceduralGarment(options);
  if (!g.ok()) return ReportError(g.status().message());
  const Status written = WriteGarmentGlb(*g, a.out);
  if (!written.ok()) return ReportError(written.message());
  PrintSummary(*g, a.out, a.json);
  return WritePreviewIfAsked(*g, a.preview) ? 0 : 1;
}

struct ImportArgs {
  std::string file;
  std::string category;
  std::vector<double> box;
  std::string up = "auto";
  int max_vertices = ImportOptions().max_vertices;
  double min_angle = ImportOptions().min_angle_deg;
  bool no_weld = false;
  std::string shape = "worn";
  double body_half_depth = 0;
  std::string out;
  std::string preview;
  bool json = false;
};

int RunGarmentImport(const ImportArgs& a) {
  ImportOptions options;
  options.category = *ParseCategory(a.category);
  if (!a.box.empty()) {
    options.canonical_box = Box3d({a.box[0], a.box[1], a.box[2]}, {a.box[3], a.box[4], a.box[5]});
  }
  if (a.up != "auto") options.up = a.up == "y" ? UpAxis::kY : UpAxis::kZ;
  options.max_vertices = a.max_vertices;
  options.min_angle_deg = a.min_angle;
  options.weld_duplicates = !a.no_weld;
  options.shape = a.shape == "flat" ? ImportShape::kFlat : ImportShape::kWorn;
  if (a.body_half_depth > 0 && options.shape != ImportShape::kFlat) {
    ReportError("--body-half-depth: only with --shape flat (a worn mesh keeps its own shape)");
    return 2;  // a usage error
  }
  options.worn.body_half_depth_m = a.body_half_depth;
  std::vector<std::string> warnings;
  StatusOr<GarmentAsset> g = ImportGarmentMesh(a.file, options, &warnings);
  for (const std::string& w : warnings) std::cerr << "vrgarment: note: " << w << "\n";
  if (!g.ok()) return ReportError(g.status().message());
  const Status written = WriteGarmentGlb(*g, a.out);
  if (!written.ok()) return ReportError(written.message());
  PrintSummary(*g, a.out, a.json);
  return WritePreviewIfAsked(*g, a.preview) ? 0 : 1;
}

int RunGarmentInfo(const std::string& file, const std::string& preview, bool json) {
  StatusOr<GarmentAsset> g = ReadGarmentGlb(file);
  if (!g.ok()) return ReportError(g.status().message());
  PrintSummary(*g, file, json);
  return WritePreviewIfAsked(*g, preview) ? 0 : 1;
}

struct BatchArgs {
  std::vector<std::string> categories;
  std::string seeds = "0:10";
  int vertices = GarmentOptions().target_vertices;
  std::string out_dir;
  bool json = false;
};

// "A:B" -> [A, B); "N" -> [N, N + 1).
Status ParseSeedRange(const std::string& text, uint64_t* begin, uint64_t* end) {
  const size_t colon = text.find(':');
  try {
    size_t used = 0;
    if (colon == std::string::npos) {
      *begin = std::stoull(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      *end = *begin + 1;
    } else {
      const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
      *begin = std::stoull(a, &used);
      if (used != a.size()) throw std::invalid_argument(text);
      *end = std::stoull(b, &used);
      if (used != b.size()) throw std::invalid_argument(text);
    }
  } catch (const std::exception&) {
    return Status::InvalidArgument("--seeds '" + text +
                                   "': expected FIRST:END (END excluded) or SEED");
  }
  if (*end <= *begin) return Status::InvalidArgument("--seeds '" + text + "': empty range");
  return Status::Ok();
}

int RunGarmentBatchCommand(const BatchArgs& a) {
  GarmentBatchOptions options;
  for (const std::string& c : a.categories) options.categories.push_back(*ParseCategory(c));
  if (options.categories.empty()) options.categories = AllCategories();
  const Status seeds = ParseSeedRange(a.seeds, &options.seed_begin, &options.seed_end);
  if (!seeds.ok()) return ReportError(seeds.message());
  options.garment.target_vertices = a.vertices;
  options.out_dir = a.out_dir;
  StatusOr<GarmentBatchResult> r = RunGarmentBatch(options);
  if (!r.ok()) return ReportError(r.status().message());
  if (a.json) {
    std::cout << r->ToJson().dump(2) << "\n";
  } else {
    std::cout << "made " << r->made << ", kept " << r->skipped << " from an earlier run; manifest "
              << r->manifest_path << "\n";
  }
  return 0;
}

int RunGarmentParams(const std::string& category, bool json) {
  std::vector<Category> categories = AllCategories();
  if (!category.empty()) categories = {*ParseCategory(category)};
  nlohmann::json j = nlohmann::json::object();
  std::ostringstream text;
  for (Category c : categories) {
    const Box3d box = CanonicalBox(c);
    text << CategoryName(c) << "  (canonical box [" << box.min.x << " " << box.min.y << " "
         << box.min.z << "] .. [" << box.max.x << " " << box.max.y << " " << box.max.z << "] m, "
         << ExpectedBoundaryLoops(c) << " openings)\n";
    for (const ParamSpec& p : ParamSpecs(c)) {
      char line[256];
      std::snprintf(line, sizeof(line), "  %-16s %7.3f .. %-7.3f %-5s  %s\n", p.name.c_str(), p.min,
                    p.max, p.unit.c_str(), p.doc.c_str());
      text << line;
    }
    j[CategoryName(c)] = CategoryParamsJson(c);
  }
  std::cout << (json ? j.dump(2) + "\n" : text.str());
  return 0;
}

// `garment make`.
void AddGarmentMakeCommand(CLI::App* garment, int* exit_code) {
  auto a = std::make_shared<MakeArgs>();
  CLI::App* make = garment->add_subcommand(
      "make",
      "Generate a garment from (category, seed): its flat pattern and its worn shape, with NOCS "
      "of the worn shape, as .glb");
  make->add_option("--category,-c", a->category, "Tshirt, Trousers, Top or Skirt")
      ->required()
      ->check(CLI::IsMember(CategoryNames()));
  make->add_option("--seed,-s", a->seed, "Seed of the shape parameters (default 0)");
  make->add_option("--vertices,-n", a->vertices, "Target vertex count, met within a few percent")
      ->capture_default_str()
      ->check(CLI::Range(300, 20000));
  make->add_option("--layer-gap", a->layer_gap, "Front/back gap mid-panel in metres")
      ->capture_default_str();
  make->add_option("--set", a->sets,
                   "Override a shape parameter, NAME=VALUE (repeatable; see `garment params`)");
  make->add_option("--out,-o", a->out, "Output .glb path")->required();
  make->add_option("--preview", a->preview,
                   "Also write a PNG: the flat pattern and the worn shape (front, side, top), "
                   "coloured by NOCS");
  make->add_flag("--json", a->json, "Print the summary as JSON");
  make->footer("Same category, seed and options give a byte-identical file.");
  make->callback([a, exit_code] { *exit_code = RunGarmentMake(*a); });
}

// `garment import`.
void AddGarmentImportCommand(CLI::App* garment, int* exit_code) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* imp = garment->add_subcommand(
      "import", "Import an OBJ/glTF/GLB garment mesh, compute its NOCS and write a .glb");
  imp->add_option("file", a->file, "Input mesh (.obj, .glb, .gltf)")->required();
  imp->add_option("--category,-c", a->category, "Tshirt, Trousers, Top or Skirt")
      ->required()
      ->check(CLI::IsMember(CategoryNames()));
  imp->add_option("--canonical-box", a->box,
                  "NOCS box as MINX MINY MINZ MAXX MAXY MAXZ in metres (canonical frame); "
                  "default: the category's built-in box")
      ->expected(6)
      ->delimiter(',');
  imp->add_option("--up", a->up,
                  "Up axis of the file: z (canonical), y (y-up, facing +z), or auto: y for glTF "
                  "(the format's convention), z for OBJ")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "z", "y"}));
  imp->add_option("--max-vertices", a->max_vertices, "Reject meshes with more vertices")
      ->capture_default_str();
  imp->add_option("--min-angle", a->min_angle,
                  "Reject triangles with a smaller angle (degrees) as degenerate")
      ->capture_default_str();
  imp->add_flag("--no-weld", a->no_weld, "Do not merge vertices with identical positions");
  imp->add_option("--shape", a->shape,
                  "worn: the mesh is the garment as worn (CLOTH3D-style), its own canonical shape; "
                  "flat: a flat two-layer pattern, given a worn shape by inflation")
      ->capture_default_str()
      ->check(CLI::IsMember({"worn", "flat"}));
  imp->add_option("--body-half-depth", a->body_half_depth,
                  "With --shape flat: half the body's depth in metres, which limits how far the "
                  "layers part (0 = round tubes)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  imp->add_option("--out,-o", a->out, "Output .glb path")->required();
  imp->add_option("--preview", a->preview, "Also write a PNG preview (see `garment make`)");
  imp->add_flag("--json", a->json, "Print the summary as JSON");
  imp->callback([a, exit_code] { *exit_code = RunGarmentImport(*a); });
}

// `garment batch`.
void AddGarmentBatchCommand(CLI::App* garment, int* exit_code) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* batch = garment->add_subcommand(
      "batch", "Generate many garments (categories x seeds) into a directory, resumably");
  batch
      ->add_option("--category,-c", a->categories,
                   "Category to make (repeatable; default: all four)")
      ->check(CLI::IsMember(CategoryNames()));
  batch->add_option("--seeds,-s", a->seeds, "Seed range FIRST:END (END excluded) or one SEED")
      ->capture_default_str();
  batch->add_option("--vertices,-n", a->vertices, "Target vertex count per garment")
      ->capture_default_str()
      ->check(CLI::Range(300, 20000));
  batch->add_option("--out-dir,-o", a->out_dir, "Output directory")->required();
  batch->add_flag("--json", a->json, "Print the result as JSON");
  batch->footer(
      "Writes <Category>_<seed 6 digits>.glb, batch.json (the options) and garments.json (the "
      "manifest). Re-running with the same options resumes: finished garments are kept.");
  batch->callback([a, exit_code] { *exit_code = RunGarmentBatchCommand(*a); });
}

// `garment info`.
void AddGarmentInfoCommand(CLI::App* garment, int* exit_code) {
  auto file = std::make_shared<std::string>();
  auto preview = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = garment->add_subcommand("info", "Summarise a garment .glb");
  info->add_option("--preview", *preview, "Also write a PNG preview (see `garment make`)");
  info->add_option("file", *file, "Garment .glb written by `garment make` or `garment import`")
      ->required();
  info->add_flag("--json", *json,
                 "Machine-readable output: category, vertex_count, triangle_count, "
                 "boundary_loops, min_angle_deg, nocs_min, nocs_max, nocs_shape, "
                 "canonical_extent_m, canonical_box, panels, regions, seed, ...");
  info->callback(
      [file, preview, json, exit_code] { *exit_code = RunGarmentInfo(*file, *preview, *json); });
}

// `garment params`.
void AddGarmentParamsCommand(CLI::App* garment, int* exit_code) {
  auto category = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* params = garment->add_subcommand(
      "params", "List the shape parameters, their ranges and the canonical box per category");
  params->add_option("--category,-c", *category, "Only this category")
      ->check(CLI::IsMember(CategoryNames()));
  params->add_flag("--json", *json, "Machine-readable output");
  params->callback(
      [category, json, exit_code] { *exit_code = RunGarmentParams(*category, *json); });
}

}  // namespace

void AddGarmentCommands(CLI::App* app, int* exit_code) {
  CLI::App* garment = app->add_subcommand(
      "garment", "Procedural garments with NOCS, mesh import and inspection (glTF binary)");
  garment->require_subcommand(1);

  AddGarmentMakeCommand(garment, exit_code);
  AddGarmentImportCommand(garment, exit_code);
  AddGarmentBatchCommand(garment, exit_code);
  AddGarmentInfoCommand(garment, exit_code);
  AddGarmentParamsCommand(garment, exit_code);
}

}  // namespace vrg
