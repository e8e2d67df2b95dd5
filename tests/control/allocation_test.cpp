// The periodic task must not touch the heap. This test binary replaces the
// global operator new/delete (all forms) and interposes malloc/calloc/
// realloc/free/aligned allocation (forwarding to glibc's __libc_* entry
// points, so there is no dlsym bootstrap problem), counts every call while a
// window is open, and checks 10^5 controller steps and 10^5 closed-loop
// periods (ControlLaw::Compute + eq. (1) from common/model) allocate
// nothing. A first test proves the counters do see allocations.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/z00_controller.hpp"
#include "common/protocol/messages.hpp"
#include "common/control/control_law.hpp"
#include "tests/support/paper_configs.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
// Single-threaded test; plain counters, read only inside the window.
volatile bool g_counting = false;
volatile long g_malloc_calls = 0;
volatile long g_new_calls = 0;
volatile long g_free_calls = 0;

void CountMalloc() {
  if (g_counting) g_malloc_calls = g_malloc_calls + 1;
}
void CountNew() {
  if (g_counting) g_new_calls = g_new_calls + 1;
}
void CountFree(void* p) {
  if (g_counting && p) g_free_calls = g_free_calls + 1;
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  CountMalloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  CountMalloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  CountMalloc();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t al, std::size_t n) {
  CountMalloc();
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  CountMalloc();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  CountMalloc();
  *out = __libc_memalign(al, n);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) {
  CountFree(p);
  __libc_free(p);
}
}

namespace {
void* NewImpl(std::size_t n) {
  CountNew();
  void* p = __libc_malloc(n ? n : 1);
  if (!p) std::abort();
  return p;
}
void* NewAligned(std::size_t n, std::align_val_t al) {
  CountNew();
  void* p = __libc_memalign(static_cast<std::size_t>(al), n ? n : 1);
  if (!p) std::abort();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return NewImpl(n); }
void* operator new[](std::size_t n) { return NewImpl(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return NewImpl(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return NewImpl(n); }
void* operator new(std::size_t n, std::align_val_t al) { return NewAligned(n, al); }
void* operator new[](std::size_t n, std::align_val_t al) { return NewAligned(n, al); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { free(p); }

namespace hil {
namespace {

constexpr int kSteps = 100000;

struct Window {
  long mallocs, news, frees;
};

class CountingWindow {
 public:
  CountingWindow() {
    g_malloc_calls = 0;
    g_new_calls = 0;
    g_free_calls = 0;
    g_counting = true;
  }
  Window Close() {
    g_counting = false;
    return {g_malloc_calls, g_new_calls, g_free_calls};
  }
  ~CountingWindow() { g_counting = false; }
};

volatile double g_sink = 0.0;

TEST(AllocationCounter, SeesNewMallocAndVectorGrowth) {
  CountingWindow w;
  int* volatile p = new int(3);
  g_sink = *p;
  delete p;
  void* volatile m = std::malloc(64);
  std::free(m);
  std::vector<double> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  g_sink = v.back();
  const Window c = w.Close();
  EXPECT_GE(c.news, 2);     // new int + vector growth
  EXPECT_GE(c.mallocs, 1);  // the raw malloc (operator new uses __libc_malloc directly)
  EXPECT_GE(c.frees, 2);
}

TEST(SpsdController, StepMakesNoHeapAllocation) {
  control::SpsdController<double> d(testing::Example2Spsd());
  control::SpsdController<float> f(testing::Example2Spsd().Cast<float>());
  const auto ref = testing::Example2Reference();
  CountingWindow w;
  double acc = 0;
  for (int k = 0; k < kSteps; ++k) {
    const auto r = ref.At(1e-3 * k);
    const auto od = d.Step({r.position_rad + 0.01, r.velocity_rad_s}, r, 1e-3);
    const auto of =
        f.Step({static_cast<float>(r.position_rad), 0.1F},
               {static_cast<float>(r.position_rad), static_cast<float>(r.velocity_rad_s),
                static_cast<float>(r.acceleration_rad_s2)},
               1e-3F);
    acc += od.u_Nm + static_cast<double>(of.u_Nm);
  }
  const Window c = w.Close();
  g_sink = acc;
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.mallocs, 0);
  EXPECT_EQ(c.frees, 0);
}

TEST(Z00Controller, StepMakesNoHeapAllocation) {
  control::Z00Controller<double> d(testing::Example2Z00());
  control::Z00Controller<float> f(testing::Example2Z00().Cast<float>());
  CountingWindow w;
  double acc = 0;
  for (int k = 0; k < kSteps; ++k) {
    const double x = std::sin(1e-3 * k);
    acc += d.Step({x, 0.2}, {0.1, 0.0, 0.0}, 1e-3).u_Nm;
    acc +=
        static_cast<double>(f.Step({static_cast<float>(x), 0.2F}, {0.1F, 0.0F, 0.0F}, 1e-3F).u_Nm);
  }
  const Window c = w.Close();
  g_sink = acc;
  EXPECT_EQ(c.news + c.mallocs + c.frees, 0);
}

TEST(PdController, StepMakesNoHeapAllocation) {
  control::PdController<double> d(testing::ExactPd(testing::Example2Plant(), 15, 5));
  control::PdController<float> f(testing::ExactPd(testing::Example2Plant(), 15, 5).Cast<float>());
  CountingWindow w;
  double acc = 0;
  for (int k = 0; k < kSteps; ++k) {
    const double x = std::sin(1e-3 * k);
    acc += d.Step({x, 0.2}, {0.1, 0.3, 0.4}, 1e-3).u_Nm;
    acc +=
        static_cast<double>(f.Step({static_cast<float>(x), 0.2F}, {0.1F, 0.3F, 0.4F}, 1e-3F).u_Nm);
  }
  const Window c = w.Close();
  g_sink = acc;
  EXPECT_EQ(c.news + c.mallocs + c.frees, 0);
}

template <typename S>
Window ClosedLoopPeriods(control::ControllerKind kind) {
  const control::ControlLawConfig lc = testing::Example2Law(kind);
  control::ControlLaw<S> law(lc);
  const model::PlantParams params = testing::Example2Plant();
  model::PlantState s{};
  model::FaultSchedule sched;
  (void)sched.Add(0.0, 1.0);
  (void)sched.Add(10.0, 0.5);  // a switch inside the window
  (void)sched.Add(30.0, 0.8);
  (void)sched.Add(40.0, 1.0);
  sched.set_delta_min(0.5);
  double sum_sq = 0.0;
  CountingWindow w;
  for (int k = 0; k < kSteps; ++k) {
    const double t = k * 1e-3;
    const auto meas = protocol::Quantize(protocol::StateMsg{s.position_rad, s.velocity_rad_s, 0});
    const auto out = law.Compute(static_cast<uint32_t>(k), meas.position_rad, meas.velocity_rad_s);
    sum_sq += (s.position_rad - out.reference_rad) * (s.position_rad - out.reference_rad);
    // Eq. (1) over the period with Δ(t) from the schedule (common/model).
    const double tau = model::ActuatorOutput(sched.ValueAt(t), out.u_Nm, params.torque_limit_Nm);
    s = model::IntegrateSegment(params, s, tau, 1e-3, 2.5e-4);
  }
  const Window c = w.Close();
  g_sink = sum_sq;
  return c;
}

TEST(ControlLaw, ComputeInClosedLoopMakesNoHeapAllocation) {
  for (auto kind : {control::ControllerKind::kSpsd, control::ControllerKind::kZ00,
                    control::ControllerKind::kPd}) {
    const Window d = ClosedLoopPeriods<double>(kind);
    EXPECT_EQ(d.news + d.mallocs + d.frees, 0) << control::ToString(kind) << " double";
    const Window f = ClosedLoopPeriods<float>(kind);
    EXPECT_EQ(f.news + f.mallocs + f.frees, 0) << control::ToString(kind) << " float";
  }
}

}  // namespace
}  // namespace hil
