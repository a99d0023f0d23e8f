// Status values: every fallible call an embedded user makes returns one; nothing here throws.
#pragma once

#include <cstdarg>
#include <cstddef>
#include <cstdio>

namespace hallucinate {

enum class StatusCode {
  ok = 0,
  file_error,        // cannot open or read the file
  truncated,         // the bytes end before the format says they do
  bad_header,        // the safetensors header is malformed (length, JSON, structure)
  unsupported_dtype, // a dtype this library does not convert
  missing_tensor,
  unexpected_tensor,
  duplicate_tensor,
  shape_mismatch,
  bad_offsets,       // tensor data out of range, overlapping, or of the wrong size
  bad_value,         // non-finite weight, negative running_var, bad eps
  metadata_mismatch, // the file's settings contradict the compile-time spec
  bad_metadata,      // a metadata value that cannot be parsed
  bad_argument,      // a caller-side mistake (null buffer, size too small, ...)
  checksum_mismatch, // the file's crc32 metadata does not match its bytes: the file is damaged
  checksum_missing,  // the caller requires a crc32 checksum and the file has none
  head_mismatch,     // the file's output head (point, laplace, a mixture of K) is not the spec's
  // The depth-image ground truth's (groundtruth/); a null buffer or a short output is a bad_argument.
  bad_image_size,    // zero width/height, or row_stride smaller than width
  bad_intrinsics,    // fx, fy not positive and finite, or cx, cy not finite
  bad_camera_pose,   // non-finite mount values, or NaN depth limits
  bad_scan_geometry, // no beams, non-positive increment, more than 360 degrees, or count mismatch
  bad_height_band,   // eps > robot_height, or NaN
  storage_mismatch,  // the file's weight storage (float, fp16, int8: metadata weight_storage) is not the spec's
};

// A status with a one-line message a user can act on. Fixed size: no allocation.
class Status {
 public:
  static constexpr std::size_t capacity = 240;

  Status() noexcept { message_[0] = '\0'; }
  static Status success() noexcept { return Status(); }

  // printf-style; the result is cut to one line of at most capacity - 1 characters.
  static Status error(StatusCode code, const char* format, ...) noexcept
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
  {
    Status s;
    s.code_ = code;
    std::va_list args;
    va_start(args, format);
    std::vsnprintf(s.message_, capacity, format, args);
    va_end(args);
    for (char* c = s.message_; *c != '\0'; ++c) {
      if (static_cast<unsigned char>(*c) < 0x20) *c = ' ';  // one line, whatever a file injected
    }
    return s;
  }

  bool ok() const noexcept { return code_ == StatusCode::ok; }
  explicit operator bool() const noexcept { return ok(); }
  StatusCode code() const noexcept { return code_; }
  const char* message() const noexcept { return ok() ? "ok" : message_; }

 private:
  StatusCode code_ = StatusCode::ok;
  char message_[capacity];
};

}  // namespace hallucinate
