# shellsmooth_base: small shared helpers (atomic file output, input files, gzip through zlib,
# XML escaping).
find_package(ZLIB REQUIRED)
shellsmooth_core_module(shellsmooth_base SOURCES atomic_file.cc gzip.cc input_file.cc xml_escape.cc
  DEPS ZLIB::ZLIB)
