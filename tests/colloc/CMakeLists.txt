target_sources(gto_tests PRIVATE colloc_derivatives_test.cpp block_tridiag_test.cpp dubins_solver_test.cpp
                                 initial_guess_test.cpp block_solver_test.cpp block_exec_test.cpp
                                 dubins_edge_parts_test.cpp flop_count_test.cpp)
if(GTO_HAVE_CUDA)
  target_sources(gto_tests PRIVATE cuda_backend_test.cpp block_exec_device.cu)
  target_link_libraries(gto_tests PRIVATE gputrajopt::cuda)
endif()
if(GTO_HAVE_IPOPT)
  target_sources(gto_tests PRIVATE ipopt_test.cpp)
endif()
# Under ASan/UBSan the big batches shrink (GTO_TEST_SANITIZE): the point there is memory
# and undefined behaviour; the accuracy targets are checked at full size in the main build.
if(GTO_SANITIZE)
  set_source_files_properties(dubins_solver_test.cpp ipopt_test.cpp TARGET_DIRECTORY gto_tests PROPERTIES
    COMPILE_DEFINITIONS GTO_TEST_SANITIZE=1)
endif()
