speedy_add_library(NAME speedy_render DEPS speedy_world speedy_robot opencv_core opencv_imgproc
                   PRIVATE_DEPS PkgConfig::OSMESA)
