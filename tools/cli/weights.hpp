// Loading a weights file into the compiled spec it was trained for: the spec comes from the file's
// metadata (beams, skip, gamma) or, for a bare state_dict without metadata, from the user's flags.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <hallucinate/io/safetensors.hpp>

#include "model.hpp"

namespace hallucinate::cli {

// What the user said on the command line; anything unset is taken from the file's metadata.
struct ShapeFlags {
  std::optional<int> beams;
  std::optional<Skip> skip;
  std::optional<std::string> gamma;  // "2", "1/2", "0.5"
};

// Table I's gammas as a ratio; false for anything else.
bool parse_gamma(const std::string& text, int& num, int& den);

// The default weights: $HALLUCINATE_WEIGHTS, else the installed share/hallucinate/default.safetensors
// next to the program, else the source tree's weights/default.safetensors.
std::string default_weights_path(const char* argv0);

// The compiled spec's shape a weights file asks for (its metadata, or the flags), and its default risk
// levels (metadata default_risk, default_far); on failure false and a one-line message naming the file.
bool read_model_shape(const io::SafetensorsView& file, const std::string& path, const ShapeFlags& flags,
                      ModelShape& shape, RiskLevels& default_levels, std::string& error);

// Reads, selects and loads; on failure nullptr and a one-line message naming the file.
std::unique_ptr<Model> load_model(const std::string& path, const ShapeFlags& flags, std::string& error);

}  // namespace hallucinate::cli
