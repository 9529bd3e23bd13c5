# Register residency, checked rather than hoped for: one ctest per listed .cu file compiles
# its device code with the real build's command (from compile_commands.json) and ptxas -v,
# and fails if a checked function has a stack frame, spills or uses local memory. No GPU needed.

# The files to check: "<name>|<source, relative to the project root>|<check>[|<exempt>]".
# <check> selects the functions to check by mangled or demangled name (".*": all; no '|' in
# it: write one entry per pattern instead); of those, the ones matching <exempt> are listed as
# exempt rather than failed, for exemptions declared in the source itself.
set(GTO_RESOURCE_CHECKS
  # Every kernel of the linalg device test; runMaySpillCaseKernel runs the cases that declare
  # kMaySpill<T> (sizes that cannot fit the register file; see tests/linalg/device_harness.cuh).
  "linalg_device_test|tests/linalg/linalg_device_test.cu|.*|runMaySpillCaseKernel"
  "linalg_device_decomp_test|tests/linalg/linalg_device_decomp_test.cu|.*|runMaySpillCaseKernel"
  # The compile-time-indexed reduction kernels: matReduceTree<K, StaticOps> and
  # matReduceOnePass<StaticOps> (names as cuda/matreduce.cu documents them). The runtime-
  # indexed (DynamicOps) and Eigen ones are baselines and may use local memory.
  "matreduce|cuda/matreduce.cu|StaticOps"
  # Every kernel of the Dubins solver: the solver, float and double, and the warm starts'
  # knots and the solutions' defects.
  "dubins_kernel|cuda/dubins_kernel.cu|.*"
  # The dense clearance kernel (one warp per trajectory).
  "clearance_kernel|cuda/clearance_kernel.cu|clearanceKernel"
)

# Every target under `dir` (recursively) whose sources include `src` gets its compile
# commands exported, so check_resources.cmake can take the real command.
function(gto_export_commands_for dir src)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY" OR type STREQUAL "UTILITY")
      continue()
    endif()
    get_target_property(tdir ${t} SOURCE_DIR)
    get_target_property(sources ${t} SOURCES)
    foreach(s IN LISTS sources)
      if(s MATCHES "\\$<")
        continue()
      endif()
      get_filename_component(abs "${s}" ABSOLUTE BASE_DIR "${tdir}")
      if(abs STREQUAL src)
        set_property(TARGET ${t} PROPERTY EXPORT_COMPILE_COMMANDS ON)
      endif()
    endforeach()
  endforeach()
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    gto_export_commands_for("${d}" "${src}")
  endforeach()
endfunction()

find_program(GTO_CUFILT NAMES cu++filt HINTS "${CUDAToolkit_BIN_DIR}")
if(NOT GTO_CUFILT)
  find_program(GTO_CUFILT NAMES c++filt)  # Itanium mangling, as nvcc's device names
endif()
set(script "${CMAKE_CURRENT_SOURCE_DIR}/check_resources.cmake")
set(db "${PROJECT_BINARY_DIR}/compile_commands.json")

foreach(entry IN LISTS GTO_RESOURCE_CHECKS)
  if(NOT entry MATCHES "^([^|]+)\\|([^|]+)\\|([^|]+)(\\|(.+))?$")
    message(FATAL_ERROR "GTO_RESOURCE_CHECKS entry '${entry}' is not <name>|<source>|<check>[|<exempt>]")
  endif()
  set(name "${CMAKE_MATCH_1}")
  set(src "${PROJECT_SOURCE_DIR}/${CMAKE_MATCH_2}")
  set(regex "${CMAKE_MATCH_3}")
  set(exemptRegex "${CMAKE_MATCH_5}")
  # A missing file still gets its test, which fails and says so.
  gto_export_commands_for("${PROJECT_SOURCE_DIR}" "${src}")
  add_test(NAME resources.${name}
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${src} -DDB=${db} -DKERNELS=${regex} -DEXEMPT=${exemptRegex}
            -DDEMANGLER=${GTO_CUFILT} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${name}
            -P ${script})
  set_tests_properties(resources.${name} PROPERTIES LABELS resources TIMEOUT 1200)
endforeach()

# The check must be able to fail: a kernel that indexes a local array at run time has a stack
# frame; compiled with the linalg test's flags, the check must name it. Passes only then.
add_test(NAME resources.canary_must_fail
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/spill_canary.cu
          -DFLAGS_FROM=${PROJECT_SOURCE_DIR}/tests/linalg/linalg_device_test.cu
          -DDB=${db} -DKERNELS=.* -DDEMANGLER=${GTO_CUFILT}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/canary -DWHAT=tests/resources/CMakeLists.txt
          -P ${script})
set_tests_properties(resources.canary_must_fail PROPERTIES LABELS resources
  PASS_REGULAR_EXPRESSION "FAIL: 1 function\\(s\\) use a stack frame, spill or local memory:\n[^\n]*stack [1-9][0-9]*[^\n]*spillCanary")
