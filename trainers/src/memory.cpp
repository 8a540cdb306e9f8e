#include "geomloss/trainers/memory.h"

#if __has_include(<malloc.h>)
#include <malloc.h>  // glibc's mallopt; also what defines __GLIBC__ here
#endif

namespace geomloss::trainers {

void retain_freed_memory() {
#if defined(__GLIBC__)
  // No mmap'd blocks: large requests come from the heap. Blocks the main arena cannot hold
  // still fall back to mmap inside glibc, so this cannot make an allocation fail.
  mallopt(M_MMAP_MAX, 0);
  // Never give the top of the heap back (the default trims at 128 kB, dynamically raised).
  mallopt(M_TRIM_THRESHOLD, -1);
#endif
}

}  // namespace geomloss::trainers
