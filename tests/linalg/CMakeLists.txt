# Linalg tests: host sources always; device comparisons only with CUDA.
target_sources(gto_tests PRIVATE
  matrix_base_test.cpp
)
if(GTO_HAVE_CUDA)
  target_sources(gto_tests PRIVATE
  )
endif()
