# The wire protocol: liftgym/v1/liftgym.proto compiled for C++ (liftgym::proto) and Python.
add_library(liftgym_proto STATIC liftgym/v1/liftgym.proto)
add_library(liftgym::proto ALIAS liftgym_proto)
protobuf_generate(TARGET liftgym_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(liftgym_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(liftgym_proto PUBLIC protobuf::libprotobuf)

# Python modules for clients/python, generated into the build tree (see clients/CMakeLists.txt).
set(LIFTGYM_PYTHON_GEN_DIR ${PROJECT_BINARY_DIR}/python/liftgym/_proto CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${LIFTGYM_PYTHON_GEN_DIR}/liftgym_pb2.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LIFTGYM_PYTHON_GEN_DIR}
  COMMAND protobuf::protoc --python_out=${LIFTGYM_PYTHON_GEN_DIR}
          -I ${CMAKE_CURRENT_SOURCE_DIR}/liftgym/v1 ${CMAKE_CURRENT_SOURCE_DIR}/liftgym/v1/liftgym.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/liftgym/v1/liftgym.proto
  COMMENT "Generating Python protocol module")
add_custom_target(liftgym_proto_python ALL
                  DEPENDS ${LIFTGYM_PYTHON_GEN_DIR}/liftgym_pb2.py)

# Conversion between the wire messages and the env layer's types, shared by server and clients.
liftgym_add_library(liftgym_wire wire
  SOURCES src/convert.cc
  PUBLIC_LIBS liftgym::proto liftgym::env)
