imutester_add_test(tst_log_readers LABEL unit COST 3 LIBS imutester_logs)
imutester_add_test(tst_log_timing LABEL unit LIBS imutester_logs)
