#include "knobfusion/pipeline/open_input.hpp"

#include "knobfusion/camera/openni2_source.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/synth/synthetic_sequence.hpp"

namespace kf {

bool is_synthetic_spec(const std::string& input) {
  return input.rfind("synthetic", 0) == 0;
}

std::unique_ptr<Sequence> open_input(const std::string& input, const DatasetOptions& options,
                                     std::size_t max_frames) {
  if (is_synthetic_spec(input)) {
    if (options.camera)
      throw Error(
          "--camera describes a dataset folder's camera; a synthetic sequence takes "
          "fx=...,fy=...,width=... in its spec");
    return std::make_unique<synth::SyntheticSequence>(synth::parse_synthetic_spec(input));
  }
  if (is_openni2_input(input)) return open_openni2(input, options, max_frames);
  return open_dataset_folder(input, options);
}

}  // namespace kf
