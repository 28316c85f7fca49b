imutester_core_module(allan DEPS imutester_io Threads::Threads)
# The kernels' AVX-512 clones must add and multiply as the AVX2 and baseline ones do (neither has
# FMA): no contraction, so every clone gives the same bits.
target_compile_options(imutester_allan PRIVATE -ffp-contract=off)
