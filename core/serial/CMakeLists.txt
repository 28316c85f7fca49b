imutester_core_module(serial DEPS PkgConfig::LIBSERIALPORT Threads::Threads imutester_protocol imutester_sim)
