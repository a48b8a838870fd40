// File helpers whose errors name the file.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/status.h"

namespace vrg {

// The whole file, or NotFound / IoError naming `path`.
StatusOr<std::string> ReadFileToString(const std::string& path);

// Writes `data` to a temporary file beside `path`, flushes it to disk and renames it over `path`,
// so readers see either the old file or the complete new one, never a partial write.
// Creates missing parent directories. `sync` = false skips the fsync (still atomic against a
// killed process, not against power loss), for many small files such as zarr chunks.
Status WriteFileAtomic(const std::string& path, std::string_view data, bool sync = true);

// Whether `file` lies inside `folder` (or below it) once both are made absolute and "..", "." and
// symbolic links are resolved: how a file named by another file (a glTF buffer, a texture) is
// kept from reaching elsewhere. An empty folder is the working directory.
bool PathInsideFolder(const std::string& file, const std::string& folder);

// The sizes of the regular files in `path` and below it (or of `path` itself), in bytes; 0 when
// it does not exist.
uint64_t DiskBytes(const std::string& path);

}  // namespace vrg
