# Ipopt, optional: the IpoptBackend (src/ipopt_backend.cpp), our interior-point solver's
# cross-check and benchmark baseline. Found with pkg-config (Debian: coinor-libipopt-dev).
# GTO_IPOPT: AUTO (use it if found), ON (required), OFF. Defines GTO_HAVE_IPOPT and, when
# found, the imported target PkgConfig::IPOPT (its include directories are -isystem, which
# keeps Ipopt's header warnings out of our -Werror builds).
set(GTO_IPOPT AUTO CACHE STRING "Build the Ipopt backend: AUTO (if pkg-config finds ipopt), ON (required), OFF")
set_property(CACHE GTO_IPOPT PROPERTY STRINGS AUTO ON OFF)
set(GTO_HAVE_IPOPT OFF)
if(NOT GTO_IPOPT STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
  endif()
  if(IPOPT_FOUND)
    set(GTO_HAVE_IPOPT ON)
    message(STATUS "gputrajopt: Ipopt ${IPOPT_VERSION} (the ipopt backend is built)")
  elseif(GTO_IPOPT STREQUAL "ON")
    message(FATAL_ERROR "GTO_IPOPT=ON but pkg-config found no ipopt (install coinor-libipopt-dev)")
  else()
    message(STATUS "gputrajopt: Ipopt not found (pkg-config ipopt); building without the ipopt backend")
  endif()
endif()
