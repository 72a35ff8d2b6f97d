# The drivetrain simulator (mbs_host's engine). cvode_adapter.cpp is the only file that includes
# SUNDIALS; the plugin is reached through dlopen and its C header only.
target_sources(bevelsim PRIVATE plugin.cpp model.cpp cvode_adapter.cpp simulator.cpp results.cpp)
target_link_libraries(bevelsim PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared
                                       SUNDIALS::sunlinsolklu_shared
                                       SUNDIALS::sunmatrixdense_shared SUNDIALS::sunmatrixsparse_shared
                                       ${CMAKE_DL_LIBS})
