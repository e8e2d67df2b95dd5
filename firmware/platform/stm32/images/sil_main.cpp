// Software-in-the-loop on the MCU: the firmware's control task (app::
// ControlTask, as hil-mcu-firmware runs it on CAN1) closes the loop on the
// plant emulator compiled into the image, over the in-memory bus in lockstep:
// every State and Command is a real frame through the codec and E2E checks,
// and the plant side is the same lockstep stepper (hil_plant/core/
// lockstep_plant.hpp) that hil-sim and hil-plant run: the bus's quantisation,
// u held over the period, eq. (1) with RK4 in double. One of the two named
// composition points where firmware code links the plant model.
//
// The controller runs in image_scalar.hpp's scalar (float, or the Q16 fixed-point type with a Q32 integrator);
// the scenario is compiled in (hil-scenario-header). Output by semihosting:
// a trajectory row every 10 ms, the run's figures and instruction counts:
// "control_step" (the control law alone, ControlLaw::Compute on the
// measurement in S as the task calls it, over the first 20 000 periods) and
// "task_period" (Poll + ServiceLockstep: decode, E2E, law, encode), via TIM2
// under QEMU -icount shift=0, see
// instruction_counter.hpp). Command line (tools/run-qemu IMAGE ARG...):
// duration=S shortens the run (tools/size-report's stack probe uses it),
// rows=0 leaves out the trajectory. Exit status 0 when the run completed without a
// rejected step and without actuator saturation.
#include <cmath>
#include <cstdint>

#include "common/protocol/messages.hpp"
#include "common/control/control_law.hpp"
#include "firmware/app/control_task.hpp"
#include "common/bus/memory_bus.hpp"
#include "firmware/platform/stm32/command_line.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/images/image_scalar.hpp"
#include "firmware/platform/stm32/instruction_counter.hpp"
#include "firmware/platform/stm32/semihosting.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/emulator/run_metrics.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

using Scalar = hil::stm32f4::ImageScalar;
constexpr const char* kScalarName = hil::stm32f4::kImageScalarName;

namespace {

using hil::stm32f4::ConsoleLine;
using hil::stm32f4::InstructionCounter;
using hil::stm32f4::PrintLine;
namespace scenario = hil::sil_scenario;

constexpr double kRowIntervalS = 0.01;  // trajectory decimation [s]

// Instructions per step: min, max, mean over the run.
struct CostStats {
  std::uint32_t min = ~0U;
  std::uint32_t max = 0;
  std::uint64_t sum = 0;
  std::uint64_t n = 0;
  void Add(std::uint32_t c) {
    min = c < min ? c : min;
    max = c > max ? c : max;
    sum += c;
    ++n;
  }
};

// The counter read itself, subtracted from every measurement.
std::uint32_t CounterOverhead() {
  const std::uint32_t a = InstructionCounter::Now();
  const std::uint32_t b = InstructionCounter::Now();
  return b - a;
}

void PrintFigure(const char* name, double value, const char* unit) {
  ConsoleLine line;
  line.Append("figure ").Append(name).Append(' ').AppendScientific(value, 6).Append(' ').Append(
      unit);
  PrintLine(line);
}

// A figure over an empty window is not printed (absent, never 0).
void PrintFigure(const char* name, const hil::plant::Figure& value, const char* unit) {
  if (value) PrintFigure(name, *value, unit);
}

// The controller-side node id of the in-memory bus (as on CAN).
constexpr std::uint8_t kNode = 0;

void PrintCost(const char* name, const CostStats& c) {
  ConsoleLine line;
  line.Append("cost ")
      .Append(name)
      .Append(" scalar=")
      .Append(kScalarName)
      .Append(" instructions min=")
      .AppendUnsigned(c.min)
      .Append(" mean=")
      .AppendUnsigned(c.n ? c.sum / c.n : 0)
      .Append(" max=")
      .AppendUnsigned(c.max)
      .Append(" steps=")
      .AppendUnsigned(c.n);
  PrintLine(line);
}

struct SilArgs {
  double duration_s = scenario::kDurationS;
  double rows = 1.0;  // 0: no trajectory rows
};

SilArgs ReadCommandLine() {
  SilArgs a;
  char command_line[128];
  if (hil::stm32f4::semihosting::CommandLine(command_line, sizeof(command_line))) {
    (void)hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "duration"),
                                     a.duration_s);
    (void)hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "rows"), a.rows);
  }
  return a;
}

void PrintHeader(std::uint64_t periods) {
  ConsoleLine line;
  line.Append("# hil-mcu-sil scenario=")
      .Append(scenario::kName)
      .Append(" scalar=")
      .Append(kScalarName)
      .Append(" rate_hz=")
      .AppendFixed(scenario::kControlRateHz, 1)
      .Append(" periods=")
      .AppendUnsigned(periods);
  PrintLine(line);
  PrintLine("# columns: t_s x_rad xbar_rad u_Nm tau_Nm");
}

void PrintRow(double t_s, double x_rad, double xbar_rad, double u_Nm, double tau_Nm) {
  ConsoleLine line;
  line.AppendFixed(t_s, 3)
      .Append(' ')
      .AppendFixed(x_rad, 7)
      .Append(' ')
      .AppendScientific(xbar_rad, 8)
      .Append(' ')
      .AppendFixed(u_Nm, 6)
      .Append(' ')
      .AppendFixed(tau_Nm, 6);
  PrintLine(line);
}

// Counts only the control law's instructions: a twin of the task's law is fed
// the same inputs for the first kLawCostPeriods periods (the task's figure
// includes decoding, E2E and encoding).
constexpr std::uint64_t kLawCostPeriods = 20000;

class SilRun {
 public:
  explicit SilRun(double period_s)
      : plant_(scenario::MakePlantConfig(period_s), kNode, scenario::kCommandLatencyS),
        law_config_(scenario::MakeLawConfig(period_s)),
        task_(TaskConfig(law_config_), bus_.a()),
        law_twin_(law_config_) {
    hil::protocol::CanFrame start{};
    (void)hil::protocol::Encode(
        hil::protocol::RunControlMsg{hil::protocol::RunCommand::kStartLockstep,
                                     static_cast<std::uint32_t>(std::llround(period_s * 1e9)), 0},
        kNode, start);
    (void)bus_.b().Send(start);
    task_.Poll();
    // As the task runs it without an observer: u and status, no θ̂ or
    // reference doubles (ControlLaw::set_detail).
    law_twin_.set_detail(false);
    InstructionCounter::Start();
    overhead_ = CounterOverhead();
  }

  // Period k; false if the task did not answer (the run ends there, and fails).
  bool Period(std::uint64_t k, bool print_row) {
    const hil::model::PlantState sampled = plant_.emulator().state();
    const double t_k = plant_.emulator().time_s();
    const hil::protocol::CanFrame state_frame = plant_.StateFrame();
    (void)bus_.b().Send(state_frame);

    const std::uint32_t c0 = InstructionCounter::Now();
    task_.Poll();
    (void)task_.ServiceLockstep();
    const std::uint32_t c1 = InstructionCounter::Now();
    task_cost_.Add(c1 - c0 - overhead_);
    if (k < kLawCostPeriods) CountLaw(k, state_frame);

    hil::protocol::CanFrame reply{};
    while (bus_.b().Receive(reply)) (void)plant_.Offer(reply);
    if (!plant_.answered()) return false;
    const double u = plant_.command_Nm();
    const hil::plant::PeriodRecord rec = plant_.Advance();
    const double x_d = law_config_.reference.At(t_k).position_rad;
    hil::plant::AddPeriod(metrics_, rec, x_d, u);
    if (print_row) PrintRow(t_k, sampled.position_rad, sampled.position_rad - x_d, u, rec.tau_Nm);
    return true;
  }

  // The run's figures and costs; the exit status (0: no rejected step, no
  // saturation).
  int Report(std::uint64_t unanswered) const {
    const hil::plant::MetricsSummary s = metrics_.Summary();
    PrintFigure("peak_abs_u", s.peak_abs_u_Nm, "Nm");
    PrintFigure("peak_abs_tau", s.peak_abs_tau_Nm, "Nm");
    PrintFigure("saturated_fraction", s.saturated_fraction, "1");
    PrintFigure("rms_xbar_after_5s", s.rms_error_after_5s_rad, "rad");
    PrintFigure("max_abs_xbar_after_5s", s.max_abs_error_after_5s_rad, "rad");
    PrintFigure("mean_abs_u_healthy", s.mean_abs_u_healthy_Nm, "Nm");
    PrintFigure("mean_abs_u_faulty", s.mean_abs_u_faulty_Nm, "Nm");
    const std::uint64_t rejected = task_.counters().rejected_by_controller + unanswered;
    PrintFigure("rejected_steps", static_cast<double>(rejected), "1");
    PrintCost("control_step", step_cost_);
    PrintCost("task_period", task_cost_);
    return (rejected == 0 && s.saturated_fraction.value_or(0.0) == 0.0) ? 0 : 1;
  }

 private:
  static hil::app::ControlTaskConfig TaskConfig(const hil::control::ControlLawConfig& law) {
    hil::app::ControlTaskConfig c;
    c.law = law;
    c.node_id = kNode;
    c.status_every = 0;
    return c;
  }

  // The law as the task calls it: the State's integers scaled to S
  // (math::FromScaled) outside the count, Compute(step, Measurement<S>) inside.
  void CountLaw(std::uint64_t k, const hil::protocol::CanFrame& state_frame) {
    hil::protocol::StateRawMsg raw{};
    (void)hil::protocol::Decode(state_frame, raw);
    const hil::control::Measurement<Scalar> meas{
        hil::math::FromScaled<Scalar>(raw.position_raw,
                                      static_cast<std::int32_t>(hil::protocol::kPositionScale)),
        hil::math::FromScaled<Scalar>(raw.velocity_raw,
                                      static_cast<std::int32_t>(hil::protocol::kVelocityScale))};
    const std::uint32_t l0 = InstructionCounter::Now();
    const hil::control::ControlLawOutput out = law_twin_.Compute(static_cast<std::uint32_t>(k), meas);
    const std::uint32_t l1 = InstructionCounter::Now();
    step_cost_.Add(l1 - l0 - overhead_);
    (void)out;
  }

  hil::plant::LockstepPlant plant_;
  hil::control::ControlLawConfig law_config_;
  // The firmware's control task, exactly as hil-mcu-firmware runs it on
  // CAN1, here on the in-memory bus: every State and Command goes through
  // the protocol codec and E2E checks.
  hil::bus::MemoryBus<8> bus_;
  hil::app::ControlTask<Scalar> task_;
  hil::control::ControlLaw<Scalar> law_twin_;
  hil::plant::RunMetrics metrics_;
  CostStats step_cost_, task_cost_;
  std::uint32_t overhead_ = 0;  // instructions of one counter read
};

}  // namespace

int main() {
  const SilArgs args = ReadCommandLine();
  const auto periods =
      static_cast<std::uint64_t>(std::llround(args.duration_s * scenario::kControlRateHz));
  const auto row_stride =
      static_cast<std::uint64_t>(std::llround(kRowIntervalS * scenario::kControlRateHz));
  PrintHeader(periods);
  static SilRun run(1.0 / scenario::kControlRateHz);  // static: off the 8 KiB stack
  std::uint64_t unanswered = 0;
  for (std::uint64_t k = 0; k < periods; ++k) {
    if (!run.Period(k, args.rows != 0.0 && k % row_stride == 0)) {
      ++unanswered;
      break;
    }
  }
  return run.Report(unanswered);
}
