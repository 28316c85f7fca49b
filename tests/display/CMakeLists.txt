# Issue 24: the bounded block pyramid (base blocks derived again from the rows).
imutester_add_test(tst_block_pyramid LABEL unit LIBS imutester_display)
