# Issue 25: specifications, verdicts, the batch report.
imutester_add_test(tst_spec LABEL unit LIBS imutester_judge)
imutester_add_test(tst_verdict LABEL unit LIBS imutester_judge imutester_noise)
imutester_add_test(tst_batch_report LABEL unit LIBS imutester_judge)
imutester_add_test(tst_model_band LABEL unit LIBS imutester_judge imutester_noise imutester_allan)
