liftgym_add_test(operator_desk_test SOURCES operator_desk_test.cc LIBS liftgym::bridge_station LABEL bridge)
# The tactile agent through the bridge and the digital twin's emulators (issue 5's acceptance).
liftgym_add_test(bridge_end_to_end_test SOURCES bridge_end_to_end_test.cc
                 LIBS liftgym::bridge_station liftgym::bridge_twin liftgym::agents liftgym::server
                 LABEL bridge TIMEOUT 600 SERIAL)  # about 2 min, the twin in real time: alone
target_include_directories(bridge_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# liftgym_twin and liftgym_bridge as processes with the operator console and the Python client.
add_test(NAME bridge_processes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_processes.py -v)
set_tests_properties(bridge_processes PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LIFTGYM_TWIN_BIN=$<TARGET_FILE:liftgym_twin>;LIFTGYM_BRIDGE_BIN=$<TARGET_FILE:liftgym_bridge>"
  TIMEOUT 180
  RUN_SERIAL TRUE
  LABELS bridge)
