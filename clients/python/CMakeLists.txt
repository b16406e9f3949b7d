# The pure-Python client. Its sources are copied next to the generated protocol module
# (${PROJECT_BINARY_DIR}/python/liftgym/_proto/liftgym_pb2.py, see proto/CMakeLists.txt), so that
# PYTHONPATH=${PROJECT_BINARY_DIR}/python imports a complete package from the build tree.
set(LIFTGYM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
file(GLOB_RECURSE liftgym_python_sources CONFIGURE_DEPENDS
     RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/liftgym/*.py)

set(liftgym_python_outputs)
foreach(source IN LISTS liftgym_python_sources)
  set(output ${LIFTGYM_PYTHON_DIR}/${source})
  get_filename_component(output_dir ${output} DIRECTORY)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${output_dir}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${source} ${output}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source}
    COMMENT "Copying Python client ${source}"
    VERBATIM)
  list(APPEND liftgym_python_outputs ${output})
endforeach()

add_custom_target(liftgym_python ALL DEPENDS ${liftgym_python_outputs})
add_dependencies(liftgym_python liftgym_proto_python)

# The client's tests start a real server from the build tree.
if(LIFTGYM_BUILD_TESTS)
  # -v goes after "discover": before it, unittest takes "discover" for a test name.
  add_test(NAME python_client
           COMMAND /usr/bin/python3 -m unittest discover -v
                   -s ${PROJECT_SOURCE_DIR}/tests/python -p "test_*.py")
  set_tests_properties(python_client PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LIFTGYM_SERVER_BIN=$<TARGET_FILE:liftgym>"
    TIMEOUT 120
    LABELS python)
endif()
