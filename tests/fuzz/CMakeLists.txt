# Fuzz targets (README.md here). One source per target defines LLVMFuzzerTestOneInput.
#   MCA_FUZZ=ON (clang++, its own build dir, tools/run-fuzz.sh): libFuzzer executables
#     fuzz_<target> with address and undefined behaviour sanitizers.
#   normal build: replay executables fuzz_replay_<target> that run every file of
#     corpus/<target>/ and crashes/<target>/ (ctest fuzz.replay.<target>), so every crash
#     ever found stays fixed. pending/ (found, not fixed yet) is not replayed.
set(MCA_FUZZ_ALL_MODULES mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
set(MCA_FUZZ_STEREO_FILES ${PROJECT_SOURCE_DIR}/tools/mca/stereo_files.cpp)

function(mca_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(MCA_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} fuzz_${name}.cpp ${F_SOURCES})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${exe} PRIVATE MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(fuzz ${exe})
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} fuzz_${name}.cpp replay_main.cpp ${F_SOURCES})
    add_test(NAME fuzz.replay.${name}
             COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
    set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/mca)
  target_link_libraries(${exe} PRIVATE mcakit::framework ${F_LIBS})
endfunction()

if(MCA_FUZZ)
  add_custom_target(fuzz)
endif()

mca_fuzz_target(config LIBS ${MCA_FUZZ_ALL_MODULES})
mca_fuzz_target(scene LIBS ${MCA_FUZZ_ALL_MODULES})
mca_fuzz_target(frames LIBS ${MCA_FUZZ_ALL_MODULES})
mca_fuzz_target(calibration LIBS ${MCA_FUZZ_ALL_MODULES})
mca_fuzz_target(dsacon LIBS mcakit_tactile)
mca_fuzz_target(points SOURCES ${MCA_FUZZ_STEREO_FILES} LIBS mcakit_vision opencv_core)
mca_fuzz_target(image_list SOURCES ${MCA_FUZZ_STEREO_FILES} LIBS mcakit_vision opencv_core)
mca_fuzz_target(mcap LIBS mcakit::record)
find_package(nlohmann_json 3 REQUIRED)
mca_fuzz_target(live LIBS mcakit::live nlohmann_json::nlohmann_json)
if(MCA_FUZZ)
  target_include_directories(fuzz_live PRIVATE ${PROJECT_SOURCE_DIR}/framework/live/src)  # the protocol's private headers
else()
  target_include_directories(fuzz_replay_live PRIVATE ${PROJECT_SOURCE_DIR}/framework/live/src)
endif()
mca_fuzz_target(launch SOURCES ${PROJECT_SOURCE_DIR}/tools/mca/launch_file.cpp LIBS yaml-cpp mcakit_internal)
