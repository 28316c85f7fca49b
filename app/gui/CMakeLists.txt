# imutester: the desktop application.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_sources)
  add_executable(imutester ${_sources})
  set_target_properties(imutester PROPERTIES AUTOMOC ON AUTORCC ON)
  target_link_libraries(imutester PRIVATE imutester_ui imutester_warnings)
  target_include_directories(imutester PRIVATE ${PROJECT_BINARY_DIR}/generated)
  # The library's precompiled Widgets and QCustomPlot headers: main.cpp took 15 s without them.
  target_precompile_headers(imutester REUSE_FROM imutester_ui)
  target_compile_options(imutester PRIVATE -Winvalid-pch)
endif()
