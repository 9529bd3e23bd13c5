# Demos and benchmarks.
if(GTO_HAVE_CUDA)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
  find_package(nlohmann_json 3 REQUIRED)
  # The seed's matrix-reduction benchmark: ordered product of n 3x3 float matrices.
  add_executable(bench_matreduce bench_matreduce.cpp)
  target_link_libraries(bench_matreduce PRIVATE gputrajopt::cuda Boost::program_options
                        nlohmann_json::nlohmann_json gto_warnings)
endif()  # without CUDA the top-level CMakeLists.txt says once that GPU benchmarks are skipped
