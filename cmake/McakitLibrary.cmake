# The shape every mcakit library shares, in one place: a shared library mcakit_NAME with the
# alias mcakit::NAME, its version, its public include folder and its install and export.

# mca_install_library(TARGET EXPORT_SET): installs a library target into an export set.
function(mca_install_library lib export_set)
  install(TARGETS ${lib} EXPORT ${export_set}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# mca_add_shared_library(NAME SOURCES...): mcakit_NAME (mcakit::NAME, export name NAME),
# versioned with the project.
function(mca_add_shared_library name)
  add_library(mcakit_${name} SHARED ${ARGN})
  add_library(mcakit::${name} ALIAS mcakit_${name})
  set_target_properties(mcakit_${name} PROPERTIES EXPORT_NAME ${name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endfunction()

# mca_framework_library(NAME [OUTPUT_NAME FILE] SOURCES...): a framework library (the core
# or a feature library) whose public headers are include/mca/ of the calling folder, installed
# under include/mca/, its target in the export set mcakitTargets.
function(mca_framework_library name)
  cmake_parse_arguments(arg "" "OUTPUT_NAME" "SOURCES" ${ARGN})
  mca_add_shared_library(${name} ${arg_SOURCES})
  if(arg_OUTPUT_NAME)
    set_target_properties(mcakit_${name} PROPERTIES OUTPUT_NAME ${arg_OUTPUT_NAME})
  endif()
  target_include_directories(mcakit_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  mca_install_library(mcakit_${name} mcakitTargets)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/mca DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# mca_module_library(NAME SOURCES...): the shared module library mcakit_NAME (mcakit::NAME),
# its headers installed under include/mcakit/NAME/ and its targets in the export set
# mcakit_NAMETargets (a find_package component).
function(mca_module_library name)
  set(lib mcakit_${name})
  mca_add_shared_library(${name} ${ARGN})
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mcakit>)
  target_link_options(${lib} INTERFACE "LINKER:--no-as-needed")
  mca_install_library(${lib} ${lib}Targets)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mcakit/${name}
    FILES_MATCHING PATTERN "*.h")
  install(EXPORT ${lib}Targets NAMESPACE mcakit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcakit)
  export(EXPORT ${lib}Targets NAMESPACE mcakit:: FILE ${PROJECT_BINARY_DIR}/${lib}Targets.cmake)
endfunction()
