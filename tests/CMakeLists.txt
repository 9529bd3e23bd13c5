find_package(GTest 1.10 REQUIRED)
include(GoogleTest)

# One test binary for the whole suite; GPU tests inside it skip (GTEST_SKIP) without a GPU.
add_executable(gto_tests)
target_link_libraries(gto_tests PRIVATE gputrajopt Eigen3::Eigen GTest::gtest GTest::gtest_main gto_warnings)
target_include_directories(gto_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(GTO_HAVE_CUDA)
  target_link_libraries(gto_tests PRIVATE CUDA::cudart_static)
  # Eigen in device code (reference kernels) needs relaxed constexpr; 20012 is Eigen's own.
  target_compile_options(gto_tests PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr>)
  target_compile_definitions(gto_tests PRIVATE GTO_TEST_CUDA=1)
endif()

target_sources(gto_tests PRIVATE parallel_for_test.cpp)
add_subdirectory(linalg)
add_subdirectory(models)
add_subdirectory(colloc)
add_subdirectory(env)
add_subdirectory(bench)
add_subdirectory(demos)
add_subdirectory(compile_fail)
add_subdirectory(steer)
add_subdirectory(planners)
if(GTO_HAVE_CUDA)
  add_subdirectory(resources)  # after every addition to gto_tests' sources
endif()

gtest_discover_tests(gto_tests DISCOVERY_MODE PRE_TEST)

# The consumer links our library without sanitizer flags, so it only runs in plain builds.
if(NOT GTO_SANITIZE)
  add_subdirectory(install)
endif()
