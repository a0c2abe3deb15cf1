# pidloc_add_component(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library target per folder, exported as pidloc::NAME in its own export set, so that
# find_package(pidloc COMPONENTS NAME) loads only that component and its dependencies.
function(pidloc_add_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(pidloc_${name} ${ARG_SOURCES})
  add_library(pidloc::${name} ALIAS pidloc_${name})
  set_target_properties(pidloc_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME pidloc_${name})
  # <pidloc/FOLDER/...>: the build tree's include/pidloc links, or the installed include/pidloc.
  target_include_directories(pidloc_${name} PUBLIC
    $<BUILD_INTERFACE:${PIDLOC_BUILD_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(pidloc_${name} PUBLIC cxx_std_17)
  target_compile_options(pidloc_${name} PRIVATE -Wall -Wextra)
  target_link_libraries(pidloc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  install(TARGETS pidloc_${name} EXPORT pidloc-${name}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT pidloc-${name}-targets NAMESPACE pidloc::
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pidloc)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  # Headers under internal/ (the network, which pulls LibTorch in) and examples/ stay private.
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pidloc/${rel}
    FILES_MATCHING PATTERN "*.h"
    PATTERN "internal" EXCLUDE
    PATTERN "examples" EXCLUDE)
endfunction()
