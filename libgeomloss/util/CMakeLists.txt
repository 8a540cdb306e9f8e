# parallel_for.h and hashing.h are header-only; subprocess.cpp and launcher.cpp are compiled.
geomloss_add_library(util STATIC
  SOURCES src/subprocess.cpp src/launcher.cpp
  PUBLIC Threads::Threads)
