speedy_add_library(NAME speedy_hw DEPS speedy_robot speedy_controller opencv_core opencv_videoio
                   opencv_imgcodecs PRIVATE_DEPS Threads::Threads)
