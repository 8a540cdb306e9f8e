# parallel_for.h and hashing.h are header-only; subprocess.cpp is the one compiled file.
geomloss_add_library(util STATIC
  SOURCES src/subprocess.cpp
  PUBLIC Threads::Threads)
