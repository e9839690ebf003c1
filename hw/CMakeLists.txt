# The hardware backends: the Pioneer protocol (codec, client, emulator server), byte streams and the
# capture camera. Depends on robot/ only (the emulator's vision serving lives in engine/).
speedy_add_library(NAME speedy_hw
                   DEPS speedy_robot opencv_core opencv_imgproc opencv_videoio opencv_imgcodecs
                   PRIVATE_DEPS Threads::Threads)
