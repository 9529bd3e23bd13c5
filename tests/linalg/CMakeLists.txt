# Linalg tests: host sources always; device comparisons only with CUDA.
target_sources(gto_tests PRIVATE
  matrix_base_test.cpp
  core_cwise_test.cpp
  core_product_test.cpp
  core_block_test.cpp
  core_reduce_test.cpp
  core_static_test.cpp
)
if(GTO_HAVE_CUDA)
  target_sources(gto_tests PRIVATE
    linalg_device_test.cu
  )
  # nvcc's host pass rejects config.h's '#pragma GCC unroll' (#1675) until config.h is fixed.
  set_source_files_properties(linalg_device_test.cu TARGET_DIRECTORY gto_tests PROPERTIES COMPILE_OPTIONS -diag-suppress=1675)
endif()
