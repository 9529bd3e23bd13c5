target_sources(gto_tests PRIVATE colloc_derivatives_test.cpp block_tridiag_test.cpp dubins_solver_test.cpp
                                 initial_guess_test.cpp)
if(GTO_HAVE_IPOPT)
  target_sources(gto_tests PRIVATE ipopt_test.cpp)
endif()
