speedy_add_library(NAME speedy_render
  DEPS speedy_map speedy_robot opencv_core opencv_imgproc nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::OSMESA fmt::fmt opencv_imgcodecs)
