# Linalg tests: host sources always; device comparisons only with CUDA.
target_sources(gto_tests PRIVATE
  matrix_base_test.cpp
  fmadd_test.cpp
  sincos_test.cpp
  core_static_test.cpp
  decomp_rotation_test.cpp
)
# The Eigen-reference sweeps: every op at sizes 1..12 (core) and 1..16 (factorizations),
# float and double, thousands of fully unrolled functions. Under ASan/UBSan the full sweeps
# take ~6 CPU-minutes a file even at -O0 (18+ at the build type's -O2 -g), which CI's 2 cores
# cannot afford. So the sanitizer build compiles them with GTO_TEST_REDUCED_SIZES, a subset of
# the sizes that keeps size 1, small non-powers of two and the maximum (tests/linalg/case.h),
# and at -O0 -g1 (the last -O wins; line tables only, enough for the sanitizers' stack
# traces): ~2 CPU-minutes a file, where -O2 -g still takes ~10.
set(gto_linalg_sweeps
  core_cwise_test.cpp
  core_product_test.cpp
  core_block_test.cpp
  core_reduce_test.cpp
  decomp_lu_test.cpp
  decomp_cholesky_test.cpp
  decomp_cases_test.cpp
)
target_sources(gto_tests PRIVATE ${gto_linalg_sweeps})
if(GTO_SANITIZE)
  set_source_files_properties(${gto_linalg_sweeps} TARGET_DIRECTORY gto_tests PROPERTIES
    COMPILE_DEFINITIONS GTO_TEST_REDUCED_SIZES=1
    COMPILE_OPTIONS "-O0;-g1")
endif()
# With -mfma (GTO_HOST_FMA, which implies AVX) GCC 12 reports an AVX load inside Eigen's copy
# of a dynamic-size block as partly out of bounds. Eigen takes that path only when a whole
# packet is left; GCC's -Warray-bounds gives this false positive on AVX loads in 12 and 13.
if(GTO_USE_HOST_FMA AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE ${gto_linalg_sweeps} TARGET_DIRECTORY gto_tests APPEND PROPERTY
    COMPILE_OPTIONS "-Wno-array-bounds")
endif()
if(GTO_HAVE_CUDA)
  target_sources(gto_tests PRIVATE
    linalg_device_test.cu       # kernels (nvcc, device code of every case)
    linalg_device_compare.cpp   # host reference runs and comparisons (g++)
    linalg_device_decomp_test.cu      # the same for LU, Cholesky and rotations
    linalg_device_decomp_compare.cpp
  )
  # The host side only produces reference results: -O0 (the last -O wins) halves its compile
  # time; without -ffast-math the results are the same as at -O3.
  set_source_files_properties(linalg_device_compare.cpp linalg_device_decomp_compare.cpp TARGET_DIRECTORY gto_tests PROPERTIES COMPILE_OPTIONS -O0)
endif()
