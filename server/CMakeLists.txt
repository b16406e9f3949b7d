# The server layer: ZeroMQ sockets, sessions, and the request service.
liftgym_add_library(liftgym_server server
  SOURCES src/thread_pool.cc src/service.cc src/server.cc src/run_until_signal.cc
  PUBLIC_LIBS liftgym::wire liftgym::env cppzmq Threads::Threads)
target_compile_definitions(liftgym_server PRIVATE LIFTGYM_VERSION="${PROJECT_VERSION}")

add_executable(liftgym main.cc)
target_link_libraries(liftgym PRIVATE liftgym::server)
target_compile_definitions(liftgym PRIVATE LIFTGYM_VERSION="${PROJECT_VERSION}")
liftgym_set_warnings(liftgym)
