# The controller runs unchanged on the robot: it may depend on robot/ interfaces and OpenCV only,
# never on Box2D, OSMesa or serial code.
speedy_add_library(NAME speedy_controller DEPS speedy_robot opencv_core opencv_imgproc
                   PRIVATE_DEPS Threads::Threads)
