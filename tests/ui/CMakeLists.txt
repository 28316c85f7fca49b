# The GUI library's suites; a build without the GUI (the sanitizer stage) has none of them.
if(NOT IMUTESTER_BUILD_GUI)
  return()
endif()
imutester_add_test(tst_main_window LABEL gui LIBS imutester_ui TIMEOUT 60)
imutester_add_test(tst_live_window LABEL gui LIBS imutester_ui TIMEOUT 90 COST 15)
imutester_add_test(tst_export LABEL gui LIBS imutester_ui TIMEOUT 60)
imutester_add_test(tst_time_series_buffer LABEL unit LIBS imutester_ui)
# tst_main_window compares the window's Allan points with `imutester-cli adev`.
if(TARGET imutester-cli)
  add_dependencies(tst_main_window imutester-cli)
endif()
imutester_add_test(tst_reproduce LABEL gui LIBS imutester_ui TIMEOUT 60)
# Issue 15: the window as a technician first meets it (widths, units, banners, zoom, a11y).
imutester_add_test(tst_usability LABEL gui LIBS imutester_ui TIMEOUT 60)
# Issue 23: a technician's second day (the plot's room, numbers that agree, labels off the data).
imutester_add_test(tst_second_day LABEL gui LIBS imutester_ui TIMEOUT 60)
# The oversampling banners: a restored button state is not echoed as a toggle (a crash).
imutester_add_test(tst_oversampling_banners LABEL gui LIBS imutester_ui)
# Issue 23: a header-less text recording timed, named and remembered; units that cannot be right.
imutester_add_test(tst_text_mapping LABEL gui LIBS imutester_ui TIMEOUT 60)
# Issue 25: File > Report... judges a batch against a spec, as imutester-cli report.
imutester_add_test(tst_report_window LABEL gui LIBS imutester_ui TIMEOUT 120)
# Issue 24 item 2: several boards in one window (imutester-sim on pseudo-terminals), 19-24 s
# (the eight-board case 5-7 s: eight simulators at 1 kHz on two cores); issue 26's bench
# Thermal tab and live motion add about 5 s (3.2 s and 1.6 s, in-process boards).
imutester_add_test(tst_board_bench LABEL gui LIBS imutester_ui TIMEOUT 90 COST 29)
add_dependencies(tst_board_bench imutester-sim)
# Issue 26: the temperature strip, the warm-up banner and its trimmed curve, the Thermal tab.
imutester_add_test(tst_thermal_window LABEL gui LIBS imutester_ui TIMEOUT 90)
