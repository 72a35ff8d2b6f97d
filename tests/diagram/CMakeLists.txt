# SPDX-License-Identifier: MIT
# Tests of the diagram stage: file round trip and validation, interpolation, the synthetic model.
# bevelsim_mit_test(NAME SOURCES... [LIBS...]): a GoogleTest suite of the MIT part (diagram stage,
# plugin) built from the diagram objects, without the GPL core library.
function(bevelsim_mit_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES} $<TARGET_OBJECTS:bevelsim_diagram_obj>)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src/diagram ${PROJECT_SOURCE_DIR}/src/core
                             ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(${T_NAME} PRIVATE HDF5::HDF5 GTest::gtest GTest::gtest_main ${T_LIBS})
  bevelsim_warnings(${T_NAME})
  gtest_discover_tests(${T_NAME} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
endfunction()

bevelsim_mit_test(NAME test_diagram SOURCES test_diagram.cpp)

# the command line writes a file that h5py opens with no custom code (when h5py is installed)
find_program(BEVELSIM_DIAGRAM_PY NAMES python3 HINTS /opt/bevelsim/venv/bin NO_DEFAULT_PATH)
if(BEVELSIM_DIAGRAM_PY)
  execute_process(COMMAND ${BEVELSIM_DIAGRAM_PY} -c "import h5py" RESULT_VARIABLE _no_h5py OUTPUT_QUIET ERROR_QUIET)
  if(_no_h5py EQUAL 0)
    add_test(NAME diagram.h5py_opens_synthetic
      COMMAND ${CMAKE_COMMAND} -E env BEVELSIM_CLI=$<TARGET_FILE:bevelsim_cli>
              ${BEVELSIM_DIAGRAM_PY} ${CMAKE_CURRENT_SOURCE_DIR}/h5py_opens.py ${CMAKE_CURRENT_BINARY_DIR}/h5py_check.h5)
    set_tests_properties(diagram.h5py_opens_synthetic PROPERTIES LABELS "integration")
  endif()
endif()

# the command line: `diagrams info` on the plugin tests' synthetic file, and a usage error
add_test(NAME diagram.cli_info COMMAND bevelsim_cli diagrams info ${PROJECT_BINARY_DIR}/tests/plugin/synthetic.h5)
set_tests_properties(diagram.cli_info PROPERTIES FIXTURES_REQUIRED bvs_synthetic LABELS "integration"
  PASS_REGULAR_EXPRESSION "bevelsim-diagram 1\\.0.*teeth 10/41.*coast flank")
add_test(NAME diagram.cli_usage_error COMMAND bevelsim_cli diagrams synth --out x.h5 --stiffness "3 mm")
set_tests_properties(diagram.cli_usage_error PROPERTIES LABELS "integration" WILL_FAIL TRUE)
add_test(NAME diagram.cli_usage_message COMMAND bevelsim_cli diagrams synth --out x.h5 --stiffness "3 mm")
set_tests_properties(diagram.cli_usage_message PROPERTIES LABELS "integration"
  PASS_REGULAR_EXPRESSION "--stiffness 3 mm: has the dimension of length, expected stiffness")
