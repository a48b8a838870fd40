// Helpers shared by the tests of every module at or above sim/ (header-only).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace vrg::testing {

// A fresh scratch directory for one test.
inline std::string ScratchDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/vrg_" + name;
  std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v =
        (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint8_t(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// The cells of the Markdown table in `path` whose header line starts with `header` (trimmed,
// without the outer pipes), one vector per body row; empty when the file or table is missing.
inline std::vector<std::vector<std::string>> MarkdownTableRows(const std::string& path,
                                                               const std::string& header) {
  std::ifstream doc(path);
  std::vector<std::vector<std::string>> rows;
  bool in_table = false;
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind(header, 0) == 0) {
      in_table = true;
      continue;
    }
    if (!in_table || line.rfind("| ---", 0) == 0) continue;
    if (line.empty() || line[0] != '|') break;
    std::vector<std::string> cells;
    for (size_t a = 1, b; (b = line.find(" |", a)) != std::string::npos; a = b + 2) {
      std::string c = line.substr(a, b - a);
      c.erase(0, c.find_first_not_of(' '));
      cells.push_back(c);
    }
    rows.push_back(cells);
  }
  return rows;
}

// "F,V,3" as a Markdown table shows it: "(F, V, 3)".
inline std::string ShapeAsDocumented(std::string shape) {
  for (size_t k = 0; (k = shape.find(',', k)) != std::string::npos; k += 2)
    shape.insert(k + 1, " ");
  return "(" + shape + ")";
}
}  // namespace vrg::testing
