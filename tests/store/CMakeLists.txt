imutester_add_test(tst_table_import LABEL unit LIBS imutester_store)
imutester_add_test(tst_adev_columns LABEL integration LIBS Qt6::Core)
add_dependencies(tst_adev_columns imutester-cli)
imutester_add_test(tst_sample_store LABEL integration LIBS imutester_store imutester_serial imutester_io)
