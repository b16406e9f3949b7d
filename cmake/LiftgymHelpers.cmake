# Shared build settings for liftgym targets.

# Warnings for the project's own code; generated code and third-party headers are exempt.
function(liftgym_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  if(LIFTGYM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# liftgym_add_library(<name> <alias> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# One library per folder, exported under liftgym::<alias>, headers under <folder>/include.
function(liftgym_add_library name alias)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  add_library(liftgym::${alias} ALIAS ${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  liftgym_set_warnings(${name})
endfunction()

# liftgym_add_test(<name> SOURCES ... [LIBS ...] [LABEL layer] [TIMEOUT s] [COST c] [SERIAL])
# One GoogleTest executable per unit; each TEST becomes its own ctest entry. COST makes ctest -j
# start a long unit first; SERIAL runs its tests alone (a real-time twin must not share the
# cores with CPU-bound tests).
function(liftgym_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT;LABEL;COST" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  liftgym_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_COST)
    set(ARG_COST 0)
  endif()
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABEL}" COST ${ARG_COST}
                                  RUN_SERIAL ${serial})
endfunction()
