# The env layer: spaces, values, the Env interface, the registry and the simulated cells.
# Knows nothing of sockets or protobuf. Public headers live in include/liftgym/env; each cell's
# sources in its own folder (fixtures/, tactile/), included as "tactile/...".
liftgym_add_library(liftgym_env env
  SOURCES
    src/errors.cc src/tensor.cc src/value.cc src/space.cc src/rng.cc src/options.cc
    src/registry.cc src/checked_env.cc src/physics_world.cc
    fixtures/block_push_env.cc
    tactile/ur10_kinematics.cc tactile/tactile_cell.cc tactile/primitives.cc
    tactile/object_description.cc tactile/object_body.cc
    tactile/optoforce_sensor.cc tactile/robotiq_gripper_model.cc tactile/signal_stats.cc
    tactile/tactile_envs.cc tactile/exploration.cc
  PUBLIC_LIBS PkgConfig::BULLET Eigen3::Eigen)
target_include_directories(liftgym_env PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(liftgym_env PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(liftgym_env PRIVATE LIFTGYM_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
