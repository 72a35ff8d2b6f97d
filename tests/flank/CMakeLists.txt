# One test executable per test_*.cpp (so that helpers working in parallel never edit one list);
# test_cli_*.cpp run the command line and are labelled integration, the others unit — except the suites
# that run the whole stage on the bundled gear sets (generation, ease-off, penetration, synthesis): those are
# integration too (seconds in release, minutes in the Debug ASan build, which runs the unit label).
file(GLOB _bvs_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_t ${_bvs_tests})
  get_filename_component(_n ${_t} NAME_WE)
  string(REPLACE "test_" "flank_" _name ${_n})
  if(_n MATCHES "^test_cli_" OR _n MATCHES "^test_(generate|easeoff|penetration|synthesis)$")
    bevelsim_test(NAME ${_name} SOURCES ${_t} LABELS integration)
    if(_n MATCHES "^test_cli_")
      add_dependencies(${_name} bevelsim_cli)
    endif()
  else()
    bevelsim_test(NAME ${_name} SOURCES ${_t} LABELS unit)
  endif()
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()
