# CUDA kernels: the ordered 3x3 matrix-product reduction (bench_matreduce) for now.
# Only sources in this folder include CUDA runtime headers; matreduce.h is plain C++.
add_library(gputrajopt_cuda STATIC matreduce.cu)
add_library(gputrajopt::cuda ALIAS gputrajopt_cuda)
set_target_properties(gputrajopt_cuda PROPERTIES EXPORT_NAME cuda)  # gputrajopt::cuda when installed too
# Users write #include "cuda/matreduce.h", in the tree and after install alike.
target_include_directories(gputrajopt_cuda PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/gputrajopt>)
target_link_libraries(gputrajopt_cuda
  PUBLIC gputrajopt
  PRIVATE $<BUILD_INTERFACE:gto_warnings> $<BUILD_INTERFACE:Eigen3::Eigen> CUDA::cudart_static)
# Eigen::Matrix3f in device code (the Eigen reduction variant) needs relaxed constexpr; #20012
# is Eigen's own (__host__ __device__ on defaulted functions).
target_compile_options(gputrajopt_cuda PRIVATE
  $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -diag-suppress=20012>)
install(TARGETS gputrajopt_cuda EXPORT gputrajoptTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES matreduce.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gputrajopt/cuda)
