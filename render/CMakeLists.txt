# Two libraries, one include path (speedy/render/*.hpp, namespace speedy::render):
# - speedy_render_params (lighting.cpp, camera_realism.cpp, scene_realism.cpp): the lighting and
#   the webcam's and the scene's realism, their ranges, draws and JSON, without a renderer: what the
#   configuration file's [lighting] and [realism.camera|scene] sections and a trial's record hold.
#   No OSMesa: the robot-only build (SPEEDY_WITH_SIM=OFF) reads and records them as the full one
#   does. It shares the headers of the renderer, which it does not define: a robot-only target that
#   uses it fails to link.
# - speedy_render (the rest): the OSMesa lab renderer, the simulated camera and the dataset labels
#   and poses. Not built without SPEEDY_WITH_SIM.
set(render_param_sources lighting.cpp camera_realism.cpp scene_realism.cpp)
speedy_add_library(NAME speedy_render_params SOURCES ${render_param_sources}
  DEPS speedy_map speedy_robot opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
if(SPEEDY_WITH_SIM)
  speedy_add_library(NAME speedy_render EXCLUDE ${render_param_sources}
    DEPS speedy_render_params speedy_map speedy_robot opencv_core opencv_imgproc
         nlohmann_json::nlohmann_json
    PRIVATE_DEPS PkgConfig::OSMESA fmt::fmt opencv_imgcodecs)
endif()
