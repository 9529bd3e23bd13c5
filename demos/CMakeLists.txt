# Demos and benchmarks.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)

# The batch solver as a command-line tool (CSV in, CSV out).
add_executable(solve_edges solve_edges.cpp)
target_link_libraries(solve_edges PRIVATE gputrajopt Boost::program_options gto_warnings)

# Runtime of the collocation solver per backend (the seed's figures 1-3), JSON output.
add_executable(bench_trajopt bench_trajopt.cpp)
target_link_libraries(bench_trajopt PRIVATE gputrajopt Boost::program_options nlohmann_json::nlohmann_json
                      gto_warnings)

# The block solver's phases on the CPU block runner: calls, rounds, lanes, time per item.
add_executable(phase_census phase_census.cpp)
target_link_libraries(phase_census PRIVATE gputrajopt Boost::program_options gto_warnings)

if(GTO_HAVE_CUDA)
  target_link_libraries(solve_edges PRIVATE gputrajopt::cuda)
  target_link_libraries(bench_trajopt PRIVATE gputrajopt::cuda)
  # The seed's matrix-reduction benchmark: ordered product of n 3x3 float matrices.
  add_executable(bench_matreduce bench_matreduce.cpp)
  target_link_libraries(bench_matreduce PRIVATE gputrajopt::cuda Boost::program_options
                        nlohmann_json::nlohmann_json gto_warnings)
endif()  # without CUDA the top-level CMakeLists.txt says once that GPU benchmarks are skipped

# Planning through a forest with the batch planners (issue 5's demo); README's first command.
if(TARGET gputrajopt_planners)
  add_executable(forest_dubins forest_dubins.cpp)
  target_link_libraries(forest_dubins PRIVATE gputrajopt_planners Boost::program_options nlohmann_json::nlohmann_json
                        gto_warnings)
  # Our batch planners against OMPL's RRT*, PRM*, BIT* and SST through ompl::tools::Benchmark
  # (.log files for ompl_benchmark_statistics, summary table, JSON for scripts/plot_planners.py).
  # OMPL's control planners are in libompl, which gputrajopt_planners already links.
  add_executable(bench_planners bench_planners.cpp)
  target_link_libraries(bench_planners PRIVATE gputrajopt_planners Boost::program_options
                        nlohmann_json::nlohmann_json gto_warnings)
endif()
