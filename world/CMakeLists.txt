speedy_add_library(NAME speedy_world DEPS speedy_robot PRIVATE_DEPS box2d::box2d)
