imutester_core_module(store DEPS imutester_io Threads::Threads)
