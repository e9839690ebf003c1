# Three libraries, one include path (speedy/world/*.hpp, namespace speedy::world):
# - speedy_map (map/): the lab model, the ARIA .map reader and writer, dock geometry, the robot's
#   footprint and the reachable floor. No Box2D: the controller may link it (the lab map on the
#   robot, for navigation).
# - speedy_sim_params (sim/, sim_realism.cpp): the simulator's parameters (world::SimConfig) and the
#   realism draws of the robot and sonar, without the simulator: what the configuration file's [sim]
#   and [realism.sim] sections and a trial's record hold. No Box2D: the robot-only build
#   (SPEEDY_WITH_SIM=OFF) reads and records them as the full one does. It shares sim/'s headers,
#   whose simulator classes it does not define: a robot-only target that uses one fails to link.
# - speedy_sim (sim/, the rest): the simulated robot in a Box2D lab (body, traction, stall bits,
#   sonar, odometry) and scripted drives. Only the engine's simulation part links it; the
#   controller and render never do. Not built without SPEEDY_WITH_SIM.
speedy_add_library(NAME speedy_map FOLDER map DEPS speedy_robot)
set(sim_param_sources sim_realism.cpp)
speedy_add_library(NAME speedy_sim_params FOLDER sim SOURCES ${sim_param_sources}
                   DEPS speedy_map speedy_robot)
if(SPEEDY_WITH_SIM)
  speedy_add_library(NAME speedy_sim FOLDER sim EXCLUDE ${sim_param_sources}
                     DEPS speedy_sim_params speedy_map speedy_robot PRIVATE_DEPS box2d::box2d)
endif()
