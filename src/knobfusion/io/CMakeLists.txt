kf_add_module(NAME kf_io DEPS kf_core PNG::PNG PkgConfig::LIBDEFLATE JPEG::JPEG TBB::tbb nlohmann_json::nlohmann_json
              Threads::Threads)
