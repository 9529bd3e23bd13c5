# Register-residency check, run by ctest (cmake -P): compiles one .cu file's device code to a
# throw-away cubin with the exact command the real build uses (taken from
# compile_commands.json), with ptxas in verbose mode, and fails if any checked function has a
# stack frame, spill stores, spill loads or local memory. Needs no GPU.
#
#   -DSOURCE=<abs path of the .cu file>       file to check
#   -DDB=<build>/compile_commands.json         where the real build's command is found
#   -DFLAGS_FROM=<abs path of another .cu>     optional: compile SOURCE with that file's flags
#                                              (for checking a scratch file, e.g. a canary)
#   -DKERNELS=<regex>                          functions to check: mangled or demangled name
#                                              matches it (".*": every function)
#   -DDEMANGLER=<cu++filt or c++filt>          optional; raw names without it
#   -DWORK=<folder>                            where the cubin goes
#   -DWHAT=<text>                              optional: names the list that SOURCE comes from
#
# Output: one line per checked function (registers, stack, spills); "FAIL:" lines name every
# offending function. Fails too when it parses no function at all (a changed ptxas output
# format must not make it pass), or when no function matches KERNELS.
cmake_minimum_required(VERSION 3.25)

function(fail)  # the arguments, concatenated exactly (ARGVn keeps their semicolons)
  set(msg "")
  math(EXPR last "${ARGC} - 1")
  foreach(i RANGE ${last})
    string(APPEND msg "${ARGV${i}}")
  endforeach()
  message(NOTICE "check_resources: FAIL: ${msg}")  # NOTICE: printed as is, not re-wrapped
  message(FATAL_ERROR "check_resources: failed (see above)")
endfunction()

foreach(v SOURCE DB KERNELS WORK)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    fail("missing -D${v}=...")
  endif()
endforeach()
if(NOT DEFINED WHAT)
  set(WHAT "GTO_RESOURCE_CHECKS in tests/resources/CMakeLists.txt")
endif()
if(NOT EXISTS "${SOURCE}")
  fail("source file ${SOURCE} does not exist (listed in ${WHAT}): its kernels cannot be checked. "
       "Create it, or remove it from the list if it was moved or renamed.")
endif()
if(NOT EXISTS "${DB}")
  fail("${DB} not found: the check takes the real compile command from it "
       "(Makefile and Ninja generators write it; tests/resources/CMakeLists.txt turns it on).")
endif()

# ---- The real build's command for SOURCE (or FLAGS_FROM) -------------------------------------
set(lookup "${SOURCE}")
if(DEFINED FLAGS_FROM AND NOT "${FLAGS_FROM}" STREQUAL "")
  set(lookup "${FLAGS_FROM}")
endif()
file(REAL_PATH "${lookup}" lookup)
file(READ "${DB}" db)
string(JSON n LENGTH "${db}")
set(cmd "")
if(n GREATER 0)
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON f GET "${db}" ${i} file)
    file(REAL_PATH "${f}" f)
    if(f STREQUAL lookup)
      string(JSON cmd GET "${db}" ${i} command)
      string(JSON dir GET "${db}" ${i} directory)
      break()
    endif()
  endforeach()
endif()
if(cmd STREQUAL "")
  fail("no compile command for ${lookup} in ${DB}: no target compiles it, or its target is "
       "defined after tests/ (tests/resources/CMakeLists.txt exports the commands of the targets "
       "that exist when it is configured).")
endif()
separate_arguments(args UNIX_COMMAND "${cmd}")

# Keep compiler, includes, defines and flags; drop output, dependency-file and architecture
# options (their real SASS targets are collected, then compiled to a cubin one at a time).
list(POP_FRONT args nvcc)
set(keep "")
set(archText "")
set(skipNext "")
foreach(a IN LISTS args)
  if(skipNext STREQUAL "drop")
    set(skipNext "")
    continue()
  elseif(skipNext STREQUAL "arch")
    string(APPEND archText " ${a}")
    set(skipNext "")
    continue()
  endif()
  if(a MATCHES "^(-o|-MT|-MF|-MQ|--output-file|--dependency-output)$")
    set(skipNext "drop")
  elseif(a MATCHES "^(-c|-MD|-MMD|--compile|--generate-dependencies-with-compile)$" OR a STREQUAL lookup)
    # dropped: replaced by -cubin SOURCE below
  elseif(a MATCHES "^(-gencode|--generate-code|-arch|--gpu-architecture|-code|--gpu-code)$")
    set(skipNext "arch")
  elseif(a MATCHES "^(-gencode|--generate-code|-arch|--gpu-architecture|-code|--gpu-code)=")
    string(APPEND archText " ${a}")
  else()
    list(APPEND keep "${a}")
  endif()
endforeach()
string(REGEX MATCHALL "sm_[0-9]+[af]?" sms "${archText}")
list(REMOVE_DUPLICATES sms)
if(NOT sms)
  fail("the real build embeds no SASS for ${lookup} (architecture options: '${archText}'): "
       "with PTX only, spills happen at JIT time and cannot be checked here.")
endif()

# ---- Compile to cubin per architecture, parse ptxas -v ----------------------------------------
file(MAKE_DIRECTORY "${WORK}")
get_filename_component(stem "${SOURCE}" NAME_WE)
set(parsed 0)
set(checked 0)
set(offenders "")
set(nOffenders 0)
set(report "")
foreach(sm IN LISTS sms)
  set(cubin "${WORK}/${stem}.${sm}.cubin")
  execute_process(
    COMMAND "${nvcc}" ${keep} -arch=${sm} -cubin -Xptxas -v -o "${cubin}" "${SOURCE}"
    WORKING_DIRECTORY "${dir}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    fail("compiling ${SOURCE} for ${sm} failed (exit ${rc}):\n${out}${err}")
  endif()
  set(text "${out}\n${err}")
  # "ptxas info : Function properties for NAME\n    S bytes stack frame, A bytes spill stores, B bytes spill loads"
  # followed, for entry functions, by "ptxas info : Used R registers, ..." on the next line.
  string(REGEX MATCHALL
    "Function properties for [^\n]+\n[ \t]*[0-9]+ bytes stack frame, [0-9]+ bytes spill stores, [0-9]+ bytes spill loads[^\n]*(\n[^\n]*Used [0-9]+ registers[^\n]*)?"
    blocks "${text}")
  set(names "")
  set(rows "")
  foreach(b IN LISTS blocks)
    string(REGEX MATCH "Function properties for ([^\n]+)\n" _ "${b}")
    string(STRIP "${CMAKE_MATCH_1}" name)
    string(REGEX MATCH "([0-9]+) bytes stack frame, ([0-9]+) bytes spill stores, ([0-9]+) bytes spill loads" _ "${b}")
    set(stack ${CMAKE_MATCH_1})
    set(st ${CMAKE_MATCH_2})
    set(ld ${CMAKE_MATCH_3})
    set(regs "?")
    set(lmem 0)
    if(b MATCHES "Used ([0-9]+) registers")
      set(regs ${CMAKE_MATCH_1})
    endif()
    if(b MATCHES "([0-9]+) bytes lmem")
      set(lmem ${CMAKE_MATCH_1})
    endif()
    list(APPEND names "${name}")
    list(APPEND rows "${regs}|${stack}|${st}|${ld}|${lmem}")
    math(EXPR parsed "${parsed} + 1")
  endforeach()
  if(NOT names)
    continue()
  endif()
  # Demangle all names at once (one per line).
  set(pretty "${names}")
  if(DEFINED DEMANGLER AND NOT "${DEMANGLER}" STREQUAL "" AND EXISTS "${DEMANGLER}")
    string(REPLACE ";" "\n" nameLines "${names}")
    file(WRITE "${WORK}/${stem}.${sm}.names" "${nameLines}\n")
    execute_process(COMMAND "${DEMANGLER}" INPUT_FILE "${WORK}/${stem}.${sm}.names"
                    RESULT_VARIABLE drc OUTPUT_VARIABLE dout ERROR_QUIET)
    if(drc EQUAL 0)
      string(REGEX REPLACE "\n$" "" dout "${dout}")
      # Brackets and semicolons would break CMake's list splitting: park them.
      string(REPLACE "[" "<gto:lb>" dout "${dout}")
      string(REPLACE "]" "<gto:rb>" dout "${dout}")
      string(REPLACE ";" "<gto:sc>" dout "${dout}")
      string(REPLACE "\n" ";" dlist "${dout}")
      list(LENGTH dlist dn)
      list(LENGTH names nn)
      if(dn EQUAL nn)
        set(pretty "${dlist}")
      endif()
    endif()
  endif()
  list(LENGTH names nn)
  math(EXPR lastName "${nn} - 1")
  foreach(i RANGE ${lastName})
    list(GET names ${i} raw)
    list(GET pretty ${i} nice)
    string(REPLACE "<gto:lb>" "[" nice "${nice}")
    string(REPLACE "<gto:rb>" "]" nice "${nice}")
    string(REPLACE "<gto:sc>" ";" nice "${nice}")
    list(GET rows ${i} row)
    if(NOT (raw MATCHES "${KERNELS}" OR nice MATCHES "${KERNELS}"))
      continue()
    endif()
    math(EXPR checked "${checked} + 1")
    string(REPLACE "|" ";" f "${row}")
    list(GET f 0 regs)
    list(GET f 1 stack)
    list(GET f 2 st)
    list(GET f 3 ld)
    list(GET f 4 lmem)
    set(line "${sm} regs ${regs} stack ${stack} spill-st ${st} spill-ld ${ld}: ${nice}")
    string(APPEND report "  ${line}\n")
    if(NOT (stack EQUAL 0 AND st EQUAL 0 AND ld EQUAL 0 AND lmem EQUAL 0))
      string(APPEND offenders "\n  ${line}")
      math(EXPR nOffenders "${nOffenders} + 1")
    endif()
  endforeach()
endforeach()

message("check_resources: ${SOURCE}: ${parsed} functions parsed, ${checked} matching '${KERNELS}':\n${report}")
if(parsed EQUAL 0)
  fail("parsed no function from ptxas -v output for ${SOURCE}: has its format changed? Output was:\n${text}")
endif()
if(checked EQUAL 0)
  fail("no function of ${SOURCE} matches '${KERNELS}': renamed kernels? Nothing was checked.")
endif()
if(nOffenders GREATER 0)
  fail("${nOffenders} function(s) use a stack frame, spill or local memory:${offenders}")
endif()
message("check_resources: PASS: no stack frame, spill or local memory in ${checked} functions")
