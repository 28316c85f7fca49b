# libFuzzer targets, built only in the fuzz configuration (CMakePresets.json "fuzz": clang,
# -DIMUTESTER_FUZZ=ON, every module instrumented; scripts/fuzz.sh builds and runs them). Each
# fuzz_<module>_<name>.cpp becomes target fuzz_<module>_<name>, linked with the module's own
# library (imutester_<module>, which brings the modules it needs). Its seed corpus is
# corpus/<module>_<name>/. The target `fuzzers` builds them all.
if(NOT IMUTESTER_FUZZ)
  return()
endif()
add_custom_target(fuzzers)
file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(_source ${_fuzzers})
  get_filename_component(_name ${_source} NAME_WE)
  string(REGEX REPLACE "^fuzz_([a-z0-9]+)_.*$" "\\1" _module ${_name})
  add_executable(${_name} ${_source})
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${_name} PRIVATE imutester_${_module} imutester_warnings)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(fuzzers ${_name})
endforeach()
