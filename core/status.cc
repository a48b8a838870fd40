#include "core/status.h"

namespace vrg {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kNotFound:
      return "not found";
    case StatusCode::kDataLoss:
      return "data loss";
    case StatusCode::kFailedPrecondition:
      return "failed precondition";
    case StatusCode::kInternal:
      return "internal error";
    case StatusCode::kIoError:
      return "i/o error";
  }
  return "unknown";
}

Status Status::AtField(StatusCode code, const std::string& file, const std::string& field,
                       const std::string& what) {
  return Status(code, file + ": field '" + field + "': " + what);
}

Status Status::AtOffset(StatusCode code, const std::string& file, int64_t offset,
                        const std::string& what) {
  return Status(code, file + ": byte " + std::to_string(offset) + ": " + what);
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  return Status(code_, context + ": " + message_);
}

}  // namespace vrg
