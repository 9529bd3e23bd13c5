# The CPU library: everything that does not need nvcc. Headers under include/gto are part of it.
add_library(gputrajopt version.cpp dubins_edge.cpp cpu_backends.cpp dubins_flops.cpp)
# The environment layer (include/gto/env): forests, scenario files, dense clearance checks.
# nlohmann_json is header-only and used only in scenario.cpp: nothing for the package config.
find_package(nlohmann_json 3 REQUIRED)
target_sources(gputrajopt PRIVATE env/forest.cpp env/scenario.cpp env/clearance.cpp env/clearance_batch.cpp)
target_link_libraries(gputrajopt PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
add_library(gputrajopt::gputrajopt ALIAS gputrajopt)
target_include_directories(gputrajopt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(gputrajopt PUBLIC cxx_std_17)
target_compile_definitions(gputrajopt PRIVATE GTO_VERSION_STRING="${PROJECT_VERSION}"
                                              GTO_WITH_CUDA=$<BOOL:${GTO_HAVE_CUDA}>)
find_package(Threads REQUIRED)
target_link_libraries(gputrajopt PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:gto_warnings>)
set_target_properties(gputrajopt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS gputrajopt EXPORT gputrajoptTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Ipopt backend (cmake/ipopt.cmake). The library is static, so its private link items
# are exported as well: the build links the imported target, the installed package the same
# libraries by full path (the package config does not define PkgConfig::IPOPT).
if(GTO_HAVE_IPOPT)
  target_sources(gputrajopt PRIVATE ipopt_backend.cpp)
  set(gto_ipopt_installed_libs)
  foreach(lib IN LISTS IPOPT_LINK_LIBRARIES)
    list(APPEND gto_ipopt_installed_libs "$<INSTALL_INTERFACE:${lib}>")
  endforeach()
  target_link_libraries(gputrajopt PRIVATE $<BUILD_INTERFACE:PkgConfig::IPOPT> ${gto_ipopt_installed_libs})
  target_compile_definitions(gputrajopt PUBLIC GTO_HAVE_IPOPT=1)
endif()
