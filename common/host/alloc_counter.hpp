// Counts heap allocations of the whole process: operator new (all forms) is
// replaced, and malloc/calloc/realloc are wrapped at link time
// (-Wl,--wrap=...), so the periodic task can prove it allocates nothing.
// Link the `hil_alloc_counter` library to get it; the count is a relaxed
// atomic, cheap enough to leave on.
#pragma once

#include <cstdint>

namespace hil::host {

[[nodiscard]] uint64_t AllocationCount();

}  // namespace hil::host
