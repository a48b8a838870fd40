// A folder of files from one fuzz input, for the parsers that read from disk (recordings, zarr
// stores, garment files). Input format: repeated [u8 name length][name][u32 content length,
// little-endian, clamped to what is left][content]. Names are relative paths of [A-Za-z0-9._-/]
// without ".." (anything else is skipped), so the harness itself never writes outside its folder.
// The folder is made fresh under /dev/shm (or /tmp) and removed by the destructor.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace vrg::fuzz {

class FileTree {
 public:
  // One file `name` holding the whole input.
  FileTree(const std::string& name, const uint8_t* data, size_t size) {
    MakeRoot();
    if (!root_.empty()) Write(name, data, size);
  }
  // The packed format above.
  FileTree(const uint8_t* data, size_t size) {
    MakeRoot();
    size_t at = 0;
    while (!root_.empty() && at < size) {
      const size_t name_len = data[at++];
      if (at + name_len + 4 > size) break;
      const std::string name(reinterpret_cast<const char*>(data + at), name_len);
      at += name_len;
      uint32_t len;
      std::memcpy(&len, data + at, 4);
      at += 4;
      const size_t n = std::min<size_t>(len, size - at);
      if (SafeName(name)) Write(name, data + at, n);
      at += n;
    }
  }
  ~FileTree() {
    std::error_code ec;
    if (!root_.empty()) std::filesystem::remove_all(root_, ec);
  }
  const std::string& root() const { return root_; }

 private:
  void MakeRoot() {
    char tmpl[] = "/dev/shm/vrg-fuzz-XXXXXX";
    char tmpl2[] = "/tmp/vrg-fuzz-XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (!d) d = mkdtemp(tmpl2);
    root_ = d ? d : "";
  }
  static bool SafeName(const std::string& n) {
    if (n.empty() || n[0] == '/' || n.find("..") != std::string::npos) return false;
    for (char c : n) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-' || c == '/';
      if (!ok) return false;
    }
    return true;
  }
  void Write(const std::string& name, const uint8_t* bytes, size_t n) {
    const std::filesystem::path p = std::filesystem::path(root_) / name;
    std::error_code ec;
    std::filesystem::create_directories(p.parent_path(), ec);
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes), n);
  }
  std::string root_;
};

}  // namespace vrg::fuzz
