# shellsmooth_base: small shared helpers (atomic file output).
shellsmooth_core_module(shellsmooth_base SOURCES atomic_file.cc)
