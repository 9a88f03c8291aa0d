footfall_add_module(core
  LIBS Eigen3::Eigen opencv_core fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_LIBS yaml-cpp)
