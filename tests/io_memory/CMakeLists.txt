# Peak-memory tests of every decoder on adversarial inputs they build themselves, measured by a
# counting global allocator linked into this binary only (docs/formats.md "Memory").
shellsmooth_add_test(io_memory_test
  counting_allocator.cc
  nastran_memory_test.cc
  msh_memory_test.cc
  document_memory_test.cc
  gzip_memory_test.cc
  LIBS shellsmooth_formats shellsmooth_msh shellsmooth_proto_convert ZLIB::ZLIB)
