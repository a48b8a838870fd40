// JSON field access whose errors name the file and the field's path ("FILE: field 'a.b[2]': ..."):
// the first error sticks, later reads return defaults. Shared by the recording header and the
// render configuration parsers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "core/vec.h"

namespace vrg {

// Field access with errors that name the file and the JSON path; the first error sticks.
class JsonFields {
 public:
  explicit JsonFields(const std::string& file) : file_(file) {}
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  void Fail(const std::string& field, const std::string& what) {
    if (status_.ok()) status_ = Status::AtField(StatusCode::kDataLoss, file_, field, what);
  }
  const nlohmann::json* Member(const nlohmann::json& obj, const std::string& key,
                               const std::string& path) {
    if (!ok()) return nullptr;
    if (!obj.is_object()) {
      Fail(path, "expected an object");
      return nullptr;
    }
    auto it = obj.find(key);
    if (it == obj.end()) {
      Fail(Join(path, key), "missing");
      return nullptr;
    }
    return &*it;
  }
  double Number(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return 0;
    if (!v->is_number() || !std::isfinite(v->get<double>())) {
      Fail(Join(path, key), "expected a finite number");
      return 0;
    }
    return v->get<double>();
  }
  int64_t Int(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return 0;
    if (!v->is_number_integer()) {
      Fail(Join(path, key), "expected an integer");
      return 0;
    }
    return v->get<int64_t>();
  }
  uint64_t UInt(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return 0;
    if (v->is_number_unsigned()) return v->get<uint64_t>();
    if (!v->is_number_integer() || v->get<int64_t>() < 0) {
      Fail(Join(path, key), "expected a non-negative integer");
      return 0;
    }
    return static_cast<uint64_t>(v->get<int64_t>());
  }
  bool Bool(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return false;
    if (!v->is_boolean()) {
      Fail(Join(path, key), "expected true or false");
      return false;
    }
    return v->get<bool>();
  }
  std::string String(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return "";
    if (!v->is_string()) {
      Fail(Join(path, key), "expected a string");
      return "";
    }
    return v->get<std::string>();
  }
  // A flat numeric array whose length is a multiple of `stride`.
  const nlohmann::json* Array(const nlohmann::json& obj, const std::string& key,
                              const std::string& path, size_t stride) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return nullptr;
    if (!v->is_array()) {
      Fail(Join(path, key), "expected an array");
      return nullptr;
    }
    if (v->size() % stride != 0) {
      Fail(Join(path, key), "length " + std::to_string(v->size()) + " is not a multiple of " +
                                std::to_string(stride));
      return nullptr;
    }
    return v;
  }
  // [x, y, z] numbers.
  Vec3d Vec3(const nlohmann::json& obj, const std::string& key, const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return {};
    if (!v->is_array() || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
        !(*v)[2].is_number()) {
      Fail(Join(path, key), "expected [x, y, z] numbers");
      return {};
    }
    return {(*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>()};
  }
  // [lo, hi] numbers with lo <= hi.
  std::array<double, 2> Range(const nlohmann::json& obj, const std::string& key,
                              const std::string& path) {
    const nlohmann::json* v = Member(obj, key, path);
    if (!v) return {0, 0};
    if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
        (*v)[0].get<double>() > (*v)[1].get<double>()) {
      Fail(Join(path, key), "expected [min, max] numbers with min <= max");
      return {0, 0};
    }
    return {(*v)[0].get<double>(), (*v)[1].get<double>()};
  }
  bool Has(const nlohmann::json& obj, const std::string& key) const {
    return obj.is_object() && obj.contains(key);
  }
  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string file_;
  Status status_;
};

// Parses a whole JSON document; a syntax error names the file, the line and the column
// ("FILE:12:7: not valid JSON: ...").
inline StatusOr<nlohmann::json> ParseJsonDocument(const std::string& text,
                                                  const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the byte after the last one read.
    const size_t at = std::min(text.size(), e.byte > 0 ? static_cast<size_t>(e.byte - 1) : 0);
    const size_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
    const size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
    const size_t column =
        line == 1 ? at + 1 : at - (line_start == std::string::npos ? 0 : line_start);
    std::string what = e.what();
    const size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return Status::InvalidArgument(file + ":" + std::to_string(line) + ":" +
                                   std::to_string(column) + ": not valid JSON: " + what);
  }
}

}  // namespace vrg
