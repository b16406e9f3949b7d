# Bridge tests, one folder per device protocol; tests/support (polling, the test server) for all.
include_directories(${PROJECT_SOURCE_DIR}/tests)
add_subdirectory(rtde)
add_subdirectory(robotiq)
add_subdirectory(optoforce)
add_subdirectory(twin)
add_subdirectory(cell)
add_subdirectory(station)
