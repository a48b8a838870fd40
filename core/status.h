// Status and StatusOr: the error type of every fallible operation in VR-Garment.
//
// A failed Status carries a message that names *where* the problem is: the file, and inside it the
// field (JSON pointer, attribute or option name) or byte offset. Build messages with the helpers
// below so that every stage words its errors the same way, e.g.
//   shirt.glb: field 'meshes[0].extras.vrgarment.category': unknown category "Shirt"
//   take3.vrgrec: byte 4096: record checksum mismatch
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace vrg {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // a bad option or parameter value
  kNotFound,         // a missing file or key
  kDataLoss,         // a corrupt or truncated file
  kFailedPrecondition,
  kInternal,
  kIoError,
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status DataLoss(std::string message) {
    return Status(StatusCode::kDataLoss, std::move(message));
  }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }
  static Status IoError(std::string message) {
    return Status(StatusCode::kIoError, std::move(message));
  }

  // "FILE: field 'FIELD': WHAT".
  static Status AtField(StatusCode code, const std::string& file, const std::string& field,
                        const std::string& what);
  // "FILE: byte OFFSET: WHAT".
  static Status AtOffset(StatusCode code, const std::string& file, int64_t offset,
                         const std::string& what);

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "ok" or "<code name>: <message>".
  std::string ToString() const;

  // Prefixes the message with "CONTEXT: " (no-op on ok).
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status saying why there is none.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    if (status_.ok()) status_ = Status::Internal("StatusOr constructed from an ok Status");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace vrg

// Returns from the enclosing function if `expr` (a Status) is not ok.
// (The local's name carries the line, so nested uses in lambdas do not shadow each other.)
#define VRG_RETURN_IF_ERROR(expr) \
  VRG_RETURN_IF_ERROR_IMPL_(VRG_CONCAT_(vrg_status_, __LINE__), expr)
#define VRG_RETURN_IF_ERROR_IMPL_(tmp, expr) \
  do {                                       \
    ::vrg::Status tmp = (expr);              \
    if (!tmp.ok()) return tmp;               \
  } while (0)

#define VRG_CONCAT_INNER_(a, b) a##b
#define VRG_CONCAT_(a, b) VRG_CONCAT_INNER_(a, b)
// `VRG_ASSIGN_OR_RETURN(auto x, MakeX());` assigns the value or returns the error.
#define VRG_ASSIGN_OR_RETURN(lhs, expr) \
  VRG_ASSIGN_OR_RETURN_IMPL_(VRG_CONCAT_(vrg_statusor_, __LINE__), lhs, expr)
#define VRG_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()
