// Counts every heap allocation the process makes (malloc, calloc, realloc, operator new) while
// counting is on. Linking alloc_counter.cpp replaces the allocation functions of the binary.
#pragma once

namespace ntrfc::test {

void start_counting_allocations();
/// Stops counting and returns the number of allocations since start.
long stop_counting_allocations();

}  // namespace ntrfc::test
