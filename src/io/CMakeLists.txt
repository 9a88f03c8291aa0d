footfall_add_module(io DEPENDS core LIBS opencv_core opencv_imgcodecs PRIVATE_LIBS yaml-cpp)
