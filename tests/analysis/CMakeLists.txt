# The analysis every front end runs (core/analysis): the file job against the engine, the cache.
imutester_add_test(tst_allan_job LABEL unit LIBS imutester_analysis)
imutester_add_test(tst_source_model LABEL unit LIBS imutester_analysis)
