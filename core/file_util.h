// File helpers whose errors name the file.
#pragma once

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

}  // namespace vrg
