// Counts a test binary's heap allocations: operator new, and malloc, calloc
// and realloc called from statically linked code (Eigen's dynamic matrices and
// temporaries call malloc directly, never operator new). Link the test with
// safewalk_heap_counter (tests/CMakeLists.txt): it brings the object that
// replaces operator new and the linker's --wrap of the C allocator.
//
// SAFEWALK_ALLOC_TRACE=1 prints the call stack of every allocation counted
// (to find the one a failure reports).
#pragma once

#include <functional>

namespace safewalk::test {

/// Allocations made while f runs, by any thread.
long heap_allocations_during(const std::function<void()>& f);

}  // namespace safewalk::test
