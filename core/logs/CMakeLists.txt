# The decompressors and SQLite come from Debian (libzstd-dev, liblz4-dev, libbz2-dev, libsqlite3-dev);
# global so that the fuzz targets, which compile these sources themselves, can link them too.
pkg_check_modules(IMUTESTER_LOGS_LIBS REQUIRED IMPORTED_TARGET GLOBAL libzstd liblz4 sqlite3)
find_package(BZip2 REQUIRED)
set_target_properties(BZip2::BZip2 PROPERTIES IMPORTED_GLOBAL TRUE)
imutester_core_module(logs DEPS imutester_io PkgConfig::IMUTESTER_LOGS_LIBS BZip2::BZip2)
