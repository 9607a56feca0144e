target_sources(shellsmooth_core PRIVATE shell_mesh.cc)
