// Result codes of the ground-truth functions: they never throw and never allocate.
#pragma once

namespace hallucinate::groundtruth {

enum class Status {
  ok,
  null_pointer,       // a required buffer pointer was null
  bad_image_size,     // zero width/height, or row_stride smaller than width
  bad_intrinsics,     // fx, fy not positive and finite, or cx, cy not finite
  bad_camera_pose,    // non-finite mount values, or NaN depth limits
  bad_scan_geometry,  // no beams, non-positive increment, more than 360 degrees, or count mismatch
  bad_height_band,    // eps > robot_height, or NaN
  output_too_small,   // an output buffer holds fewer entries than the scan has beams
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::null_pointer: return "null buffer pointer";
    case Status::bad_image_size: return "bad depth image size or row stride";
    case Status::bad_intrinsics: return "bad camera intrinsics";
    case Status::bad_camera_pose: return "bad camera mount or depth limits";
    case Status::bad_scan_geometry: return "bad scan geometry";
    case Status::bad_height_band: return "bad height band (need eps <= robot_height)";
    case Status::output_too_small: return "output buffer smaller than the beam count";
  }
  return "unknown status";
}

}  // namespace hallucinate::groundtruth
