footfall_add_module(stereo DEPENDS core LIBS opencv_core opencv_imgproc opencv_calib3d PRIVATE_LIBS yaml-cpp)
