target_sources(shellsmooth_core PRIVATE brep.cc topology.cc)
