# Agents are clients like any external one: they reach envs through liftgym::client.

# The tactile agent's estimators (no sockets): geometry, CoM search, discrimination.
liftgym_add_library(liftgym_agents agents
  SOURCES tactile/discrimination.cc tactile/geometry.cc tactile/com_search.cc tactile/results.cc
  PUBLIC_LIBS liftgym::client)
target_include_directories(liftgym_agents PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The paper's CoM explorer and discrimination (issue 4), a client over the socket.
add_executable(tactile_com_agent tactile_com_agent.cc)
target_link_libraries(tactile_com_agent PRIVATE liftgym::agents Threads::Threads)
liftgym_set_warnings(tactile_com_agent)
add_executable(push_agent push_agent.cc)
target_link_libraries(push_agent PRIVATE liftgym::client)
liftgym_set_warnings(push_agent)

# tactile_rho_curve measures the simulated cell itself (Fig. 3), so it links the env layer
# in-process rather than going through a server.
add_executable(tactile_rho_curve tactile_rho_curve.cc)
target_link_libraries(tactile_rho_curve PRIVATE liftgym::env Threads::Threads)
target_compile_definitions(tactile_rho_curve PRIVATE
  LIFTGYM_RHO_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_rho_curve.py")
liftgym_set_warnings(tactile_rho_curve)
