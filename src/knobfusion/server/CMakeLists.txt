# The live system: `knobfusion serve` (knobfusion and tablet protocols, browser viewer) and the
# replay client of `knobfusion stream`. The viewer's web/ files are embedded at build time.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
if(NOT HTTPLIB_FOUND)
  message(FATAL_ERROR "cpp-httplib not found: install libcpp-httplib-dev (scripts/setup.sh does)")
endif()

file(GLOB kf_web_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)

kf_add_module(NAME kf_server DEPS kf_pipeline kf_io kf_core ZLIB::ZLIB PkgConfig::HTTPLIB
              fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
kf_embed_files(kf_server FUNCTION embedded_web_files ROOT ${CMAKE_CURRENT_SOURCE_DIR} FILES ${kf_web_files})
