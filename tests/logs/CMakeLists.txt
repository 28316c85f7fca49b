imutester_add_test(tst_log_readers LABEL unit COST 3 LIBS imutester_logs)
imutester_add_test(tst_log_timing LABEL unit LIBS imutester_logs)
imutester_add_test(tst_log_cli LABEL integration COST 4 LIBS imutester_logs)
add_dependencies(tst_log_cli imutester-cli)
