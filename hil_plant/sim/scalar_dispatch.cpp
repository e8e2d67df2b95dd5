#include "hil_plant/sim/scalar_dispatch.hpp"

namespace hil::plant {

bool RunWithScalar(host::ScalarKind scalar, const config::Scenario& s, const SimOptions& opt,
                   RunMetrics& metrics, LogSink* log,
                   const std::function<void(uint64_t, uint64_t)>& progress) {
  return host::WithScalar(scalar, [&](auto tag) {
    using S = typename decltype(tag)::type;
    return RunClosedLoop<S>(s, opt, metrics, log, progress);
  });
}

}  // namespace hil::plant
