# The env layer: spaces, values, the Env interface, the registry and the simulated envs.
# Knows nothing of sockets or protobuf.
liftgym_add_library(liftgym_env env
  SOURCES
    src/errors.cc src/tensor.cc src/value.cc src/space.cc src/rng.cc src/options.cc
    src/registry.cc src/checked_env.cc src/physics_world.cc
    fixtures/block_push_env.cc
  PUBLIC_LIBS PkgConfig::BULLET Eigen3::Eigen)
