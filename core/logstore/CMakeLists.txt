# core/logstore: a log's topic parsed once into a sample store (the window's and the CLI's path
# for logs). Its own module so that the log readers, and their fuzz targets, need no store.
imutester_core_module(logstore DEPS imutester_logs imutester_store)
