#include "recording/recording_header.h"

#include <cmath>
#include <cstdio>

#include "recording/json_fields.h"
#include "recording/record_format.h"

namespace vrg {
namespace {

using nlohmann::json;
using Fields = JsonFields;

json PoseJson(const Rigid3d& p) {
  return {{"translation", {p.translation.x, p.translation.y, p.translation.z}},
          {"rotation_wxyz", {p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z}}};
}

Rigid3d PoseFromJson(const json& obj, const std::string& path, Fields* f) {
  Rigid3d p;
  const json* t = f->Array(obj, "translation", path, 3);
  const json* q = f->Array(obj, "rotation_wxyz", path, 4);
  if (!f->ok()) return p;
  if (t->size() != 3 || q->size() != 4) {
    f->Fail(path, "translation needs 3 and rotation_wxyz 4 numbers");
    return p;
  }
  for (const json* a : {t, q}) {
    for (const json& v : *a) {
      if (!v.is_number()) f->Fail(path, "expected numbers");
    }
  }
  if (!f->ok()) return p;
  p.translation = {(*t)[0].get<double>(), (*t)[1].get<double>(), (*t)[2].get<double>()};
  p.rotation = {(*q)[0].get<double>(), (*q)[1].get<double>(), (*q)[2].get<double>(),
                (*q)[3].get<double>()};
  const double norm = std::sqrt(p.rotation.w * p.rotation.w + p.rotation.x * p.rotation.x +
                                p.rotation.y * p.rotation.y + p.rotation.z * p.rotation.z);
  if (std::abs(norm - 1) > 1e-6) f->Fail(path + ".rotation_wxyz", "not a unit quaternion");
  return p;
}

uint64_t Fnv1a(uint64_t h, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string GarmentField(const std::string& name) { return "garment." + name; }

}  // namespace

bool IsSafeName(const std::string& name) {
  if (name.empty() || name.size() > 96) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string GarmentContentHash(const GarmentAsset& g) {
  uint64_t h = 0xcbf29ce484222325ULL;
  h = Fnv1a(h, g.rest_positions.data(), g.rest_positions.size() * sizeof(Vec3f));
  h = Fnv1a(h, g.faces.data(), g.faces.size() * sizeof(g.faces[0]));
  h = Fnv1a(h, g.nocs.data(), g.nocs.size() * sizeof(Vec3f));
  h = Fnv1a(h, g.vertex_panel.data(), g.vertex_panel.size());
  h = Fnv1a(h, g.vertex_region.data(), g.vertex_region.size());
  h = Fnv1a(h, g.twin.data(), g.twin.size() * sizeof(int32_t));
  // Flat-NOCS garments hash as they did before worn shapes existed.
  h = Fnv1a(h, g.worn_positions.data(), g.worn_positions.size() * sizeof(Vec3f));
  return "fnv1a64:" + Hex64(h);
}

json ClothSimOptionsToJson(const ClothSimOptions& o) {
  json j;
  for (const ClothSimDoubleField& f : ClothSimDoubleFields()) j[f.name] = o.*(f.member);
  j["position_iterations"] = o.position_iterations;
  j["max_grasp_nodes"] = o.max_grasp_nodes;
  j["strain_limit_sweeps"] = o.strain_limit_sweeps;
  j["self_collision"] = o.self_collision;
  j["self_collision_ccd"] = o.self_collision_ccd;
  j["batched_links"] = o.batched_links;
  j["own_table_contacts"] = o.own_table_contacts;
  j["exact_table_contacts"] = o.exact_table_contacts;
  j["grasp_hinge"] = o.grasp_hinge;
  return j;
}

Status ClothSimOptionsFromJson(const json& j, const std::string& file, const std::string& field,
                               ClothSimOptions* o) {
  Fields f(file);
  for (const ClothSimDoubleField& d : ClothSimDoubleFields()) {
    // Recordings made before the strain limit and the candidate list existed ran without them.
    if ((d.member == &ClothSimOptions::strain_limit ||
         d.member == &ClothSimOptions::self_collision_skin_m) &&
        !f.Has(j, d.name)) {
      o->*(d.member) = 0;
      continue;
    }
    // ... and before continuous collisions, without them (the separation is then unused).
    if (d.member == &ClothSimOptions::self_collision_ccd_separation_m && !f.Has(j, d.name)) {
      continue;
    }
    o->*(d.member) = f.Number(j, d.name, field);
  }
  if (f.Has(j, "strain_limit_sweeps")) {
    o->strain_limit_sweeps = static_cast<int>(f.Int(j, "strain_limit_sweeps", field));
  }
  o->position_iterations = static_cast<int>(f.Int(j, "position_iterations", field));
  o->max_grasp_nodes = static_cast<int>(f.Int(j, "max_grasp_nodes", field));
  o->self_collision = f.Bool(j, "self_collision", field);
  o->self_collision_ccd = f.Has(j, "self_collision_ccd") && f.Bool(j, "self_collision_ccd", field);
  // Recordings made before the batched link solve existed ran Bullet's own.
  o->batched_links = f.Has(j, "batched_links") && f.Bool(j, "batched_links", field);
  // ... and before our table contacts, Bullet's collision pipeline (the same contacts).
  o->own_table_contacts = f.Has(j, "own_table_contacts") && f.Bool(j, "own_table_contacts", field);
  o->exact_table_contacts =
      f.Has(j, "exact_table_contacts") && f.Bool(j, "exact_table_contacts", field);
  // ... and before the hinged pinch, a rigid one.
  o->grasp_hinge = f.Has(j, "grasp_hinge") && f.Bool(j, "grasp_hinge", field);
  VRG_RETURN_IF_ERROR(f.status());
  const Status check = o->Check();
  if (!check.ok()) return Status::AtField(StatusCode::kDataLoss, file, field, check.message());
  return Status::Ok();
}

json RecordingHeaderToJson(const RecordingHeader& h) {
  const GarmentAsset& g = h.garment;
  json garment;
  garment["category"] = CategoryName(g.category);
  garment["source"] = g.source;
  garment["seed"] = g.seed ? json(*g.seed) : json(nullptr);
  garment["params"] = g.params;
  garment["layer_gap_m"] = g.layer_gap_m;
  garment["canonical_box"] = {
      {"min", {g.canonical_box.min.x, g.canonical_box.min.y, g.canonical_box.min.z}},
      {"max", {g.canonical_box.max.x, g.canonical_box.max.y, g.canonical_box.max.z}}};
  json rest = json::array(), nocs = json::array(), faces = json::array();
  for (const Vec3f& p : g.rest_positions) rest.insert(rest.end(), {p.x, p.y, p.z});
  for (const Vec3f& p : g.nocs) nocs.insert(nocs.end(), {p.x, p.y, p.z});
  for (const auto& f : g.faces) faces.insert(faces.end(), {f[0], f[1], f[2]});
  garment["rest_positions"] = std::move(rest);
  garment["nocs_shape"] = NocsShapeName(g.nocs_shape());
  if (!g.worn_positions.empty()) {
    json worn = json::array();
    for (const Vec3f& p : g.worn_positions) worn.insert(worn.end(), {p.x, p.y, p.z});
    garment["worn_positions"] = std::move(worn);
  }
  garment["faces"] = std::move(faces);
  garment["nocs"] = std::move(nocs);
  json panel = json::array(), region = json::array();
  for (Panel p : g.vertex_panel) panel.push_back(static_cast<int>(p));
  for (Region r : g.vertex_region) region.push_back(static_cast<int>(r));
  garment["vertex_panel"] = std::move(panel);
  garment["vertex_region"] = std::move(region);
  garment["twin"] = g.twin;
  garment["content_hash"] = GarmentContentHash(g);

  json j;
  j["format"] = kRecordingFormatName;
  j["format_version"] = h.format_version;
  j["software"] = {{"name", "vrgarment"},    {"version", h.software_version},
                   {"git_hash", h.git_hash}, {"build_type", h.build_type},
                   {"compiler", h.compiler}, {"bullet_version", h.bullet_version}};
  j["episode_id"] = h.episode_id;
  j["task"] = h.task;
  j["category"] = CategoryName(g.category);
  j["seed"] = h.seed;
  j["garment"] = std::move(garment);
  j["sim"] = ClothSimOptionsToJson(h.sim);
  j["table"] = {{"top_m", h.sim.table_top_m},
                {"size_x_m", h.sim.table_size_x_m},
                {"size_z_m", h.sim.table_size_z_m},
                {"thickness_m", h.sim.table_thickness_m}};
  j["world_from_canonical"] = PoseJson(h.world_from_canonical);
  j["frame_rate_hz"] = h.frame_rate_hz;
  j["input"] = {{"source", h.input_source}, {"devices", h.devices}};
  j["pilot_id"] = h.pilot_id;
  j["wall_clock_start"] = h.wall_clock_start;
  j["wall_clock_start_unix_ns"] = h.wall_clock_start_unix_ns;
  j["monotonic_anchor_ns"] = h.monotonic_anchor_ns;
  return j;
}

namespace {

// The header's fields other than the garment and the simulator: format, software, episode,
// input, clocks, placement. `category_name` and `cat` get the header's category.
void ReadEpisodeFields(const json& j, Fields* f, RecordingHeader* h, std::string* category_name,
                       std::optional<Category>* cat) {
  if (f->String(j, "format", "") != kRecordingFormatName && f->ok())
    f->Fail("format", std::string("expected \"") + kRecordingFormatName + "\"");
  const uint64_t version = f->UInt(j, "format_version", "");
  if (f->ok() && version != kRecordingFormatVersion) {
    f->Fail("format_version", "version " + std::to_string(version) + " is not supported (this " +
                                  "build reads version " + std::to_string(kRecordingFormatVersion) +
                                  ")");
  }
  h->format_version = static_cast<uint32_t>(version);
  if (const json* s = f->Member(j, "software", "")) {
    h->software_version = f->String(*s, "version", "software");
    h->git_hash = f->String(*s, "git_hash", "software");
    h->build_type = f->String(*s, "build_type", "software");
    h->compiler = f->String(*s, "compiler", "software");
    h->bullet_version = f->String(*s, "bullet_version", "software");
  }
  h->episode_id = f->String(j, "episode_id", "");
  if (f->ok() && !IsSafeName(h->episode_id))
    f->Fail("episode_id", "must be 1-96 characters of [A-Za-z0-9_-]");
  h->task = f->String(j, "task", "");
  if (f->ok() && h->task != "flattening" && h->task != "folding")
    f->Fail("task", "expected \"flattening\" or \"folding\", got \"" + h->task + "\"");
  const std::string category = f->String(j, "category", "");
  *category_name = category;
  *cat = ParseCategory(category);
  if (f->ok() && !*cat) f->Fail("category", "unknown category \"" + category + "\"");
  h->seed = f->UInt(j, "seed", "");
  h->frame_rate_hz = f->Number(j, "frame_rate_hz", "");
  if (f->ok() && !(h->frame_rate_hz > 0 && h->frame_rate_hz <= 1000))
    f->Fail("frame_rate_hz", "must be in (0, 1000]");
  if (const json* in = f->Member(j, "input", "")) {
    h->input_source = f->String(*in, "source", "input");
    if (const json* d = f->Member(*in, "devices", "input")) {
      if (!d->is_array()) f->Fail("input.devices", "expected an array of strings");
      for (size_t i = 0; f->ok() && i < d->size(); ++i) {
        if (!(*d)[i].is_string())
          f->Fail("input.devices[" + std::to_string(i) + "]", "expected a string");
        else
          h->devices.push_back((*d)[i].get<std::string>());
      }
    }
  }
  h->pilot_id = f->String(j, "pilot_id", "");
  h->wall_clock_start = f->String(j, "wall_clock_start", "");
  h->wall_clock_start_unix_ns = f->Int(j, "wall_clock_start_unix_ns", "");
  h->monotonic_anchor_ns = f->Int(j, "monotonic_anchor_ns", "");
  if (const json* w = f->Member(j, "world_from_canonical", ""))
    h->world_from_canonical = PoseFromJson(*w, "world_from_canonical", f);
}

// The garment's metadata: category (as the header's), source, seed, shape parameters, layer gap
// and canonical box.
void ReadGarmentMeta(const json* gj, const std::string& category, Fields* f, GarmentAsset* g) {
  if (f->String(*gj, "category", "garment") != category && f->ok())
    f->Fail("garment.category", "differs from the header's category \"" + category + "\"");
  g->source = f->String(*gj, "source", "garment");
  if (const json* seed = f->Member(*gj, "seed", "garment")) {
    if (seed->is_number_unsigned())
      g->seed = seed->get<uint64_t>();
    else if (!seed->is_null())
      f->Fail("garment.seed", "expected a non-negative integer or null");
  }
  if (const json* params = f->Member(*gj, "params", "garment")) {
    if (!params->is_object()) f->Fail("garment.params", "expected an object");
    for (auto it = params->begin(); f->ok() && it != params->end(); ++it) {
      if (!it.value().is_number())
        f->Fail("garment.params." + it.key(), "expected a number");
      else
        g->params[it.key()] = it.value().get<double>();
    }
  }
  g->layer_gap_m = f->Number(*gj, "layer_gap_m", "garment");
  if (const json* box = f->Member(*gj, "canonical_box", "garment")) {
    const json* mn = f->Array(*box, "min", "garment.canonical_box", 3);
    const json* mx = f->Array(*box, "max", "garment.canonical_box", 3);
    if (f->ok() && (mn->size() != 3 || mx->size() != 3 || !(*mn)[0].is_number() ||
                    !(*mn)[1].is_number() || !(*mn)[2].is_number() || !(*mx)[0].is_number() ||
                    !(*mx)[1].is_number() || !(*mx)[2].is_number())) {
      f->Fail("garment.canonical_box", "min and max need 3 numbers each");
    }
    if (f->ok()) {
      g->canonical_box.min = {(*mn)[0].get<double>(), (*mn)[1].get<double>(),
                              (*mn)[2].get<double>()};
      g->canonical_box.max = {(*mx)[0].get<double>(), (*mx)[1].get<double>(),
                              (*mx)[2].get<double>()};
    }
  }
}

// The garment's arrays: rest positions and NOCS (3 per vertex), faces, panel and region labels,
// twins, each element checked.
void ReadGarmentArrays(const json* gj, Fields* f, GarmentAsset* g) {
  auto floats3 = [&](const char* key, std::vector<Vec3f>* out) {
    const json* a = f->Array(*gj, key, "garment", 3);
    if (!a) return;
    out->resize(a->size() / 3);
    for (size_t i = 0; i < a->size() && f->ok(); ++i) {
      if (!(*a)[i].is_number()) {
        f->Fail(GarmentField(key) + "[" + std::to_string(i) + "]", "expected a number");
        return;
      }
      (&(*out)[i / 3].x)[i % 3] = (*a)[i].get<float>();
    }
  };
  floats3("rest_positions", &g->rest_positions);
  floats3("nocs", &g->nocs);
  const int64_t n = static_cast<int64_t>(g->rest_positions.size());
  if (f->ok() && n == 0) f->Fail("garment.rest_positions", "no vertices");
  if (f->ok() && static_cast<int64_t>(g->nocs.size()) != n)
    f->Fail("garment.nocs", "has " + std::to_string(g->nocs.size()) + " entries for " +
                                std::to_string(n) + " vertices");
  // Headers written before worn shapes existed have none: their NOCS is of the flat pattern.
  const std::string shape = f->ok() && f->Has(*gj, "nocs_shape")
                                ? f->String(*gj, "nocs_shape", "garment")
                                : std::string("flat");
  if (f->ok() && !ParseNocsShape(shape))
    f->Fail("garment.nocs_shape", "expected \"worn\" or \"flat\", got \"" + shape + "\"");
  if (f->ok() && shape != "worn" && f->Has(*gj, "worn_positions"))
    f->Fail("garment.worn_positions", "present, but the NOCS is flat (nocs_shape absent or flat)");
  if (f->ok() && shape == "worn") {
    floats3("worn_positions", &g->worn_positions);
    if (f->ok() && static_cast<int64_t>(g->worn_positions.size()) != n)
      f->Fail("garment.worn_positions", "has " + std::to_string(g->worn_positions.size()) +
                                            " entries for " + std::to_string(n) + " vertices");
  }
  auto ints = [&](const char* key, size_t stride, int64_t lo, int64_t hi, size_t count,
                  std::vector<int32_t>* out) {
    const json* a = f->Array(*gj, key, "garment", stride);
    if (!a) return;
    if (count > 0 && a->size() != count) {
      f->Fail(GarmentField(key),
              "has " + std::to_string(a->size()) + " entries, expected " + std::to_string(count));
      return;
    }
    out->resize(a->size());
    for (size_t i = 0; i < a->size() && f->ok(); ++i) {
      const json& v = (*a)[i];
      if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi) {
        f->Fail(GarmentField(key) + "[" + std::to_string(i) + "]",
                "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return;
      }
      (*out)[i] = static_cast<int32_t>(v.get<int64_t>());
    }
  };
  std::vector<int32_t> faces, panel, region;
  ints("faces", 3, 0, n - 1, 0, &faces);
  ints("vertex_panel", 1, 0, kNumPanels - 1, n, &panel);
  ints("vertex_region", 1, 0, kNumRegions - 1, n, &region);
  ints("twin", 1, -1, n - 1, n, &g->twin);
  if (!f->ok()) return;
  g->faces.resize(faces.size() / 3);
  for (size_t i = 0; i < g->faces.size(); ++i)
    g->faces[i] = {faces[3 * i], faces[3 * i + 1], faces[3 * i + 2]};
  for (int32_t p : panel) g->vertex_panel.push_back(static_cast<Panel>(p));
  for (int32_t r : region) g->vertex_region.push_back(static_cast<Region>(r));
}

}  // namespace

StatusOr<RecordingHeader> RecordingHeaderFromJson(const json& j, const std::string& file) {
  Fields f(file);
  RecordingHeader h;
  if (!j.is_object())
    return Status::AtField(StatusCode::kDataLoss, file, "", "header is not a JSON object");
  std::string category;
  std::optional<Category> cat;
  ReadEpisodeFields(j, &f, &h, &category, &cat);
  VRG_RETURN_IF_ERROR(f.status());
  if (const json* sim = f.Member(j, "sim", "")) {
    VRG_RETURN_IF_ERROR(ClothSimOptionsFromJson(*sim, file, "sim", &h.sim));
  }
  VRG_RETURN_IF_ERROR(f.status());
  // The garment.
  const json* gj = f.Member(j, "garment", "");
  VRG_RETURN_IF_ERROR(f.status());
  GarmentAsset& g = h.garment;
  g.category = *cat;
  ReadGarmentMeta(gj, category, &f, &g);
  VRG_RETURN_IF_ERROR(f.status());
  ReadGarmentArrays(gj, &f, &g);
  VRG_RETURN_IF_ERROR(f.status());
  h.garment_hash = f.String(*gj, "content_hash", "garment");
  VRG_RETURN_IF_ERROR(f.status());
  const std::string actual = GarmentContentHash(g);
  if (h.garment_hash != actual) {
    return Status::AtField(StatusCode::kDataLoss, file, "garment.content_hash",
                           "is " + h.garment_hash + " but the arrays hash to " + actual);
  }
  return h;
}

}  // namespace vrg
