// NumPy .npy arrays of float32 (or float64, converted) with shape [count, N] or [N], C order.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hallucinate::cli {

// false and a one-line reason for anything that is not such an array.
bool read_npy(std::string_view bytes, std::vector<float>& values, int& rows, int& cols, std::string& error);
// A '<f4' [rows, cols] array, version 1.0.
std::string write_npy(const float* values, int rows, int cols);

}  // namespace hallucinate::cli
