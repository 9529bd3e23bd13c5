# The command-line tools: outputs checked end to end, bad usage refused with status 2.
if(NOT TARGET solve_edges)
  return()
endif()
set(expect_exit ${PROJECT_SOURCE_DIR}/tests/bench/expect_exit.cmake)

add_test(NAME solve_edges_csv
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:solve_edges> -DBACKEND=parallel
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/edges.csv -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/edges_out.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_edges.cmake)
add_test(NAME solve_edges_csv_serial
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:solve_edges> -DBACKEND=serial
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/edges.csv -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/edges_out_serial.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_edges.cmake)

# <tool>_bad_<name>: ARGS must exit with status 2 and print a message matching REGEX.
function(gto_tool_bad_input tool name regex)
  add_test(NAME ${tool}_bad_${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${tool}> "-DARGS=${ARGN}" -DEXPECT_RC=2
            "-DEXPECT_REGEX=${regex}" -P ${expect_exit})
endfunction()
gto_tool_bad_input(solve_edges backend "unknown backend 'gpu'" --backend gpu ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges intervals "intervals = 1: must be in 2..4096" -n 1 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges header "header lacks column 'rho'" ${CMAKE_CURRENT_SOURCE_DIR}/no_rho.csv)
gto_tool_bad_input(solve_edges speed "--speed must be positive" --speed -2 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(solve_edges option "unrecognised option '--frobnicate'" --frobnicate)
gto_tool_bad_input(bench_trajopt intervals "bad interval count '1'" --intervals 1,8)
gto_tool_bad_input(bench_trajopt backend "unknown backend 'gpu'" --backends serial,gpu)
gto_tool_bad_input(bench_trajopt reps "--reps must be at least 1" --reps 0)
gto_tool_bad_input(bench_trajopt starts0 "starts = 0: must be in 1..7 \\(0 only with dubinsWarmStart\\)" -k 0)
gto_tool_bad_input(solve_edges starts0 "starts = 0: must be in 1..7" -k 0 ${CMAKE_CURRENT_SOURCE_DIR}/edges.csv)
gto_tool_bad_input(phase_census intervals "intervals = 1: must be in 2..4096" -n 1)
gto_tool_bad_input(phase_census precision "unknown precision 'half'" --precision half)
# The census at a small N: every edge converges and the factorization's phases are listed.
add_test(NAME phase_census_small COMMAND phase_census -n 9 --edges 5 --precision double)
set_tests_properties(phase_census_small PROPERTIES PASS_REGULAR_EXPRESSION
  "N = 9, 32 threads, double, 5 edges \\(5 converged\\).*factor #1.*per iteration: [0-9.]+ rounds")
add_test(NAME solve_edges_help COMMAND solve_edges --help)
set_tests_properties(solve_edges_help PROPERTIES PASS_REGULAR_EXPRESSION "x0,y0,th0,x1,y1,th1,rho.*--backend")
# A small real run writes its JSON.
add_test(NAME bench_trajopt_small
  COMMAND bench_trajopt --backends serial,parallel --intervals 8,16 --batch-sizes 1,3 --batch-intervals 8
          --reps 1 --json ${CMAKE_CURRENT_BINARY_DIR}/bench_small.json)
set_tests_properties(bench_trajopt_small PROPERTIES PASS_REGULAR_EXPRESSION "parallel +16 +10")
# The analytic warm start as the only start, figures 1-2 skipped: one start per edge.
add_test(NAME bench_trajopt_warm_only
  COMMAND bench_trajopt --backends serial -k 0 --dubins-warm-start --intervals none --batch-sizes 5
          --batch-intervals 16 --reps 1)
# Its FLOP rate is exact (the census counted all 5 edges, with the same iterations).
set_tests_properties(bench_trajopt_warm_only PROPERTIES PASS_REGULAR_EXPRESSION
  "flops +N +16, +5 edges: [0-9.e+]+ FLOPs .*\n3 +serial +16 +5 .* 1\\.000 +[0-9]+\\.[0-9]+  free [0-9.]+ ms\n")
# A census of 2 of the 5 edges: the rate is an estimate ("~"); with none, no rate.
add_test(NAME bench_trajopt_flop_sample
  COMMAND bench_trajopt --backends serial -k 0 --dubins-warm-start --intervals none --batch-sizes 5
          --batch-intervals 16 --reps 1 --flop-sample 2)
set_tests_properties(bench_trajopt_flop_sample PROPERTIES PASS_REGULAR_EXPRESSION
  "flops +N +16, +2 edges: .*\n3 +serial +16 +5 .* 1\\.000 +[0-9]+\\.[0-9]+~  free")
add_test(NAME bench_trajopt_no_flops
  COMMAND bench_trajopt --backends serial -k 0 --dubins-warm-start --intervals none --batch-sizes 5
          --batch-intervals 16 --reps 1 --flop-sample 0)
set_tests_properties(bench_trajopt_no_flops PROPERTIES PASS_REGULAR_EXPRESSION "3 +serial +16 +5 .* 1\\.000 +-  free"
                                                       FAIL_REGULAR_EXPRESSION "flops +N")

# bench_planners: a tiny forest, our BatchRRTstar and OMPL's RRT*, one short run each: both solve,
# no re-check failure, logs readable by ompl_benchmark_statistics where ompl-demos is installed.
if(TARGET bench_planners)
  find_program(GTO_OMPL_BENCHMARK_STATISTICS ompl_benchmark_statistics)
  set(bp_out ${CMAKE_CURRENT_BINARY_DIR}/bench_planners_smoke)
  add_test(NAME bench_planners_smoke
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:bench_planners>
            "-DARGS=--size;30;--trees;10;--planners;batch-rrtstar,rrtstar,sst;--time;0.2;--runs;1;--backend;parallel;--log;${bp_out};--json;${bp_out}.json"
            "-DEXPECT_REGEX=geometric_BatchRRTstar +1/1 +0 .*geometric_RRTstar +1/1 +0 .*control_SST +[01]/1 +0 "
            "-DLOGS=${bp_out}-seed1.log;${bp_out}-seed1-control.log" -DJSON=${bp_out}.json -DDB=${bp_out}.db
            -DSTATS=${GTO_OMPL_BENCHMARK_STATISTICS}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_planners.cmake)
  set_tests_properties(bench_planners_smoke PROPERTIES TIMEOUT 60)
  gto_tool_bad_input(bench_planners planner "unknown planner 'rrt' \\(known: batch-prm, batch-rrtstar, rrtstar, prmstar, bitstar, sst\\)"
                     --planners rrtstar,rrt)
endif()

# forest_dubins: a small generated forest on the CPU; the path is re-checked by the demo itself
# (exit 0 only if found and clear) and both files are written. Bad input: exit 2, clear message.
if(TARGET forest_dubins)
  set(fd_out ${CMAKE_CURRENT_BINARY_DIR}/forest_dubins_small)
  add_test(NAME forest_dubins_small
    COMMAND forest_dubins --size 40 --trees 12 --rho 3 --time 0.3 --backend parallel --quiet
            --svg ${fd_out}.svg --json ${fd_out}.json)
  set_tests_properties(forest_dubins_small PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "planning time +[0-9.]+ s \\(after a warm-up of [0-9.]+ ms, not counted\\).*path re-checked +[0-9]+ states, minimum clearance [0-9.]+ m \\(margin 0.000 m\\): ok.*wrote +.*\\.json")
  # Without the warm-up the first round pays the one-time costs; the run must still succeed.
  add_test(NAME forest_dubins_no_warm_up
    COMMAND forest_dubins --size 40 --trees 12 --rho 3 --time 0.2 --backend parallel --quiet --no-warm-up
            --svg "" --json "")
  set_tests_properties(forest_dubins_no_warm_up PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "planning time +[0-9.]+ s \\(no warm-up: .*path re-checked .*: ok")
  add_test(NAME forest_dubins_help COMMAND forest_dubins --help)
  set_tests_properties(forest_dubins_help PROPERTIES PASS_REGULAR_EXPRESSION "--scenario.*--seed.*--planner.*--backend.*--time")
  gto_tool_bad_input(forest_dubins planner "unknown planner 'rrt' \\(batch-prm, batch-rrtstar\\)" --planner rrt)
  gto_tool_bad_input(forest_dubins scenario "start_in_tree.json.*tree" --scenario ${PROJECT_SOURCE_DIR}/tests/env/data/start_in_tree.json)
endif()
