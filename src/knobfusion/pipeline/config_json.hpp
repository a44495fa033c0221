#pragma once
// PipelineConfig <-> JSON: the run report prints the effective settings, --config reads them.
#include <nlohmann/json.hpp>

#include "knobfusion/pipeline/pipeline_config.hpp"

namespace kf {

nlohmann::json to_json_value(const PipelineConfig& config);
// Applies the keys present in `j` on top of `config`. Throws kf::Error naming the key path
// ("icp.huber_delta_m") of an unknown key or a value of the wrong type.
void apply_json(PipelineConfig& config, const nlohmann::json& j, const std::string& source);
// Reads a JSON file and applies it; errors name the file.
void apply_json_file(PipelineConfig& config, const std::string& path);
// Throws kf::Error naming the setting that is out of range (map, ICP, backend sections).
void validate(const PipelineConfig& config);

}  // namespace kf
