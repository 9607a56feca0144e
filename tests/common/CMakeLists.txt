# core/common: gzip input/output, input files, atomic outputs.
shellsmooth_add_test(common_gzip_test gzip_test.cc LIBS shellsmooth_base)
