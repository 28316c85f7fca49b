# imutester-emu: the firmware (firmware/) on an emulated ATmega328P (simavr) with the GY-80's
# chips; built when avr-gcc and libsimavr are there, skipped with a message otherwise.
find_program(IMUTESTER_AVR_GCC avr-gcc)
find_program(IMUTESTER_MAKE NAMES make gmake)
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
if(NOT IMUTESTER_AVR_GCC OR NOT IMUTESTER_MAKE)
  message(STATUS "avr-gcc or make not found: the firmware and imutester-emu are not built "
                 "(scripts/install-deps.sh installs gcc-avr and avr-libc)")
  return()
endif()

# The firmware, by its own Makefile (the one a user runs), into the build tree.
set(_fw_dir ${PROJECT_BINARY_DIR}/firmware)
file(GLOB _fw_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/imutester/*.c
     ${PROJECT_SOURCE_DIR}/firmware/imutester/*.h)
add_custom_command(
  OUTPUT ${_fw_dir}/imutester.elf ${_fw_dir}/imutester.hex
  COMMAND ${IMUTESTER_MAKE} -s -C ${PROJECT_SOURCE_DIR}/firmware BUILD=${_fw_dir}
          CC=${IMUTESTER_AVR_GCC}
  DEPENDS ${_fw_sources} ${PROJECT_SOURCE_DIR}/firmware/Makefile
  COMMENT "Building the IMUTester firmware (avr-gcc)"
  VERBATIM)
add_custom_target(imutester-firmware ALL DEPENDS ${_fw_dir}/imutester.elf)

if(NOT SIMAVR_FOUND)
  message(STATUS "libsimavr not found: imutester-emu and its tests are not built "
                 "(scripts/install-deps.sh installs simavr, libsimavr-dev and libelf-dev)")
  return()
endif()
add_library(imutester_emu_chips STATIC Gy80Chips.cpp Gy80Chips.h)
target_link_libraries(imutester_emu_chips PRIVATE imutester_warnings)
target_include_directories(imutester_emu_chips PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(imutester-emu main.cpp EmulatedBoard.cpp EmulatedBoard.h)
target_link_libraries(imutester-emu PRIVATE imutester_emu_chips imutester_cli imutester_io
                                            PkgConfig::SIMAVR imutester_warnings)
target_compile_definitions(imutester-emu PRIVATE
                           IMUTESTER_FIRMWARE_ELF="${_fw_dir}/imutester.elf")
add_dependencies(imutester-emu imutester-firmware)
