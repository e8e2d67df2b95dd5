// Heap probes: two images that must NOT build (tests/qemu/ builds them and
// expects failure). hil-mcu-heap-probe calls malloc and fails at link time
// (the run-time has no _sbrk); hil-mcu-heap-probe-sbrk brings its own _sbrk,
// links, and is then refused by the post-link tools/internal/check-no-heap.
#include <cstddef>
#include <cstdlib>

#ifdef HIL_HEAP_PROBE_PROVIDES_SBRK
extern "C" void* _sbrk(std::ptrdiff_t) { return reinterpret_cast<void*>(-1); }
#endif

int main() {
  void* volatile p = std::malloc(16);
  return p == nullptr ? 1 : 0;
}
