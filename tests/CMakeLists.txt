# Tests mirror the source tree: tests/<folder>/*_test.cpp, test data in tests/<folder>/data/.
speedy_add_test_folder(robot DEPS speedy_robot)
speedy_add_test_folder(world DEPS speedy_world box2d::box2d)
speedy_add_test_folder(render DEPS speedy_render opencv_imgcodecs nlohmann_json::nlohmann_json)
speedy_add_test_folder(controller DEPS speedy_controller opencv_imgcodecs)
speedy_add_test_folder(hw DEPS speedy_hw)
speedy_add_test_folder(engine DEPS speedy_engine)
