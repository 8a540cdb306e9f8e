# parallel_for.h and hashing.h are header-only; subprocess.cpp, launcher.cpp, data_files.cpp,
# text_files.cpp and output_dirs.cpp are compiled (data_files.cpp finds its own file with dladdr).
geomloss_add_library(util STATIC
  SOURCES src/subprocess.cpp src/launcher.cpp src/data_files.cpp src/text_files.cpp src/output_dirs.cpp
  PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
