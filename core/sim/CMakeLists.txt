imutester_core_module(sim DEPS imutester_protocol imutester_io Eigen3::Eigen)
