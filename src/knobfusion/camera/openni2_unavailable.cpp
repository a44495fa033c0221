// The openni2:// source of a build without OpenNI2.
#include "knobfusion/camera/openni2_source.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

std::unique_ptr<Sequence> open_openni2(const std::string& input, const DatasetOptions&,
                                       std::size_t) {
  throw Error(input +
              ": this knobfusion was built without OpenNI2; install libopenni2-dev (Debian) and "
              "build again (KF_WITH_OPENNI2=AUTO finds it)");
}

}  // namespace kf
