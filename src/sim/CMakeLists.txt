find_package(embree 3 REQUIRED)
footfall_add_module(sim DEPENDS core LIBS embree opencv_core PRIVATE_LIBS yaml-cpp)
