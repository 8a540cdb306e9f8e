# parallel_for.h and hashing.h are header-only; subprocess.cpp, launcher.cpp, data_files.cpp and
# text_files.cpp are compiled (data_files.cpp finds its own file with dladdr).
geomloss_add_library(util STATIC
  SOURCES src/subprocess.cpp src/launcher.cpp src/data_files.cpp src/text_files.cpp
  PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
