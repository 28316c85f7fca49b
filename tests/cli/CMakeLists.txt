imutester_add_test(tst_cli_adev LABEL integration LIBS Qt6::Core)
add_dependencies(tst_cli_adev imutester-cli)
imutester_add_test(tst_arg_parser LABEL unit LIBS imutester_cli)
# Issue 28: the commands read a source as the window does (rate, units, gaps, derived cache).
imutester_add_test(tst_cli_source LABEL integration LIBS Qt6::Core)
add_dependencies(tst_cli_source imutester-cli)
# Issue 25: the batch report against a datasheet spec (its PDF read back by pdftotext).
imutester_add_test(tst_report_command LABEL integration LIBS Qt6::Core)
add_dependencies(tst_report_command imutester-cli)
