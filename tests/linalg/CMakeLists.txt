# Linalg tests: host sources always; device comparisons only with CUDA.
target_sources(gto_tests PRIVATE
  matrix_base_test.cpp
  sincos_test.cpp
  core_static_test.cpp
  decomp_rotation_test.cpp
)
# The Eigen-reference sweeps (every op at sizes 1..12/16, float and double) instantiate
# thousands of fully unrolled functions; under ASan/UBSan instrumentation one such file takes
# ~6 CPU-minutes even at -O0, which CI's 2 cores cannot afford. They are pure header
# arithmetic on fixed-size arrays, covered by the main build and on the device; the
# sanitizer build runs the rest.
if(NOT GTO_SANITIZE)
  target_sources(gto_tests PRIVATE
    core_cwise_test.cpp
    core_product_test.cpp
    core_block_test.cpp
    core_reduce_test.cpp
    decomp_lu_test.cpp
    decomp_cholesky_test.cpp
    decomp_cases_test.cpp
  )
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
