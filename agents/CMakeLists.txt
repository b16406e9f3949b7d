# Agents are clients like any external one: they reach envs through liftgym::client.
add_executable(push_agent push_agent.cc)
target_link_libraries(push_agent PRIVATE liftgym::client)
liftgym_set_warnings(push_agent)
