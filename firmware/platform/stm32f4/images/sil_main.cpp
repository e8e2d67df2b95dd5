// Software-in-the-loop on the MCU: the firmware's control task (app::
// ControlTask, as hil-mcu-firmware runs it on CAN1) closes the loop on the
// plant emulator compiled into the image, over the in-memory bus in lockstep:
// every State and Command is a real frame through the codec and E2E checks,
// and the plant side is the same lockstep stepper (hil_plant/core/
// lockstep_plant.hpp) that hil-sim and hil-plant run: the bus's quantisation,
// u held over the period, eq. (1) with RK4 in double. One of the two named
// composition points where firmware code links the plant model.
//
// The controller runs in HIL_SIL_SCALAR (float, or the Q16 fixed-point type with a Q32 integrator);
// the scenario is compiled in (hil-scenario-header). Output by semihosting:
// a trajectory row every 10 ms, the run's figures and instruction counts:
// "control_step" (the control law alone, over the first 20 000 periods) and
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
#include "firmware/platform/stm32f4/command_line.hpp"
#include "firmware/platform/stm32f4/console.hpp"
#include "firmware/platform/stm32f4/instruction_counter.hpp"
#include "firmware/platform/stm32f4/semihosting.hpp"
#include "hil_plant/core/lockstep_plant.hpp"
#include "hil_plant/core/run_metrics.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

#if defined(HIL_SIL_SCALAR_FIXED)
#include "common/fixed/fixed_scalar_math.hpp"
using Scalar = hil::fixed::ControlFixed;  // Q16 signals, Q32 integrator
constexpr char kScalarName[] = "fixed-q16";
#else
using Scalar = float;
constexpr char kScalarName[] = "float";
#endif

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

}  // namespace

int main() {
  char command_line[128];
  double duration_s = scenario::kDurationS;
  double rows = 1.0;
  if (hil::stm32f4::semihosting::CommandLine(command_line, sizeof(command_line))) {
    (void)hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "duration"),
                                     duration_s);
    (void)hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "rows"), rows);
  }
  const double period_s = 1.0 / scenario::kControlRateHz;
  const auto periods =
      static_cast<std::uint64_t>(std::llround(duration_s * scenario::kControlRateHz));
  const auto row_stride =
      static_cast<std::uint64_t>(std::llround(kRowIntervalS * scenario::kControlRateHz));

  static hil::plant::LockstepPlant plant(scenario::MakePlantConfig(period_s), kNode,
                                         scenario::kCommandLatencyS);
  static const hil::control::ControlLawConfig law_config = scenario::MakeLawConfig(period_s);
  // The firmware's control task, exactly as hil-mcu-firmware runs it on CAN1,
  // here on the in-memory bus: every State and Command goes through the
  // protocol codec and E2E checks, in lockstep with the plant compiled in.
  static hil::bus::MemoryBus<8> bus;
  static hil::app::ControlTaskConfig task_config;
  task_config.law = law_config;
  task_config.node_id = kNode;
  task_config.status_every = 0;
  static hil::app::ControlTask<Scalar> task(task_config, bus.a());
  // A twin of the task's control law, fed the same inputs for the first
  // kLawCostPeriods periods, only to count the instructions of the control
  // law alone (the task's figure includes decoding, E2E and encoding).
  static hil::control::ControlLaw<Scalar> law_twin(law_config);
  constexpr std::uint64_t kLawCostPeriods = 20000;
  static hil::plant::RunMetrics metrics;

  {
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

  {
    hil::protocol::CanFrame start{};
    (void)hil::protocol::Encode(
        hil::protocol::RunControlMsg{hil::protocol::RunCommand::kStartLockstep,
                                     static_cast<std::uint32_t>(std::llround(period_s * 1e9)), 0},
        kNode, start);
    (void)bus.b().Send(start);
    task.Poll();
  }

  InstructionCounter::Start();
  const std::uint32_t overhead = CounterOverhead();
  CostStats step_cost, task_cost;
  std::uint64_t unanswered = 0;
  for (std::uint64_t k = 0; k < periods; ++k) {
    const hil::model::PlantState sampled = plant.emulator().state();
    const double t_k = plant.emulator().time_s();
    const hil::protocol::CanFrame state_frame = plant.StateFrame();
    (void)bus.b().Send(state_frame);

    const std::uint32_t c0 = InstructionCounter::Now();
    task.Poll();
    (void)task.ServiceLockstep();
    const std::uint32_t c1 = InstructionCounter::Now();
    task_cost.Add(c1 - c0 - overhead);

    if (k < kLawCostPeriods) {
      hil::protocol::StateMsg meas{};
      (void)hil::protocol::Decode(state_frame, meas);
      const std::uint32_t l0 = InstructionCounter::Now();
      const hil::control::ControlLawOutput out =
          law_twin.Compute(static_cast<std::uint32_t>(k), meas.position_rad, meas.velocity_rad_s);
      const std::uint32_t l1 = InstructionCounter::Now();
      step_cost.Add(l1 - l0 - overhead);
      (void)out;
    }

    hil::protocol::CanFrame reply{};
    while (bus.b().Receive(reply)) (void)plant.Offer(reply);
    if (!plant.answered()) {
      ++unanswered;
      break;  // the task stopped answering: the run ends here, and fails
    }
    const double u = plant.command_Nm();
    const hil::plant::PeriodRecord rec = plant.Advance();

    const double x_d = law_config.reference.At(t_k).position_rad;
    const double xbar = sampled.position_rad - x_d;
    hil::plant::AddPeriod(metrics, rec, x_d, u);
    if (rows != 0.0 && k % row_stride == 0) {
      ConsoleLine line;
      line.AppendFixed(t_k, 3)
          .Append(' ')
          .AppendFixed(sampled.position_rad, 7)
          .Append(' ')
          .AppendScientific(xbar, 8)
          .Append(' ')
          .AppendFixed(u, 6)
          .Append(' ')
          .AppendFixed(rec.tau_Nm, 6);
      PrintLine(line);
    }
  }

  const hil::plant::MetricsSummary s = metrics.Summary();
  PrintFigure("peak_abs_u", s.peak_abs_u_Nm, "Nm");
  PrintFigure("peak_abs_tau", s.peak_abs_tau_Nm, "Nm");
  PrintFigure("saturated_fraction", s.saturated_fraction, "1");
  PrintFigure("rms_xbar_after_5s", s.rms_error_after_5s_rad, "rad");
  PrintFigure("max_abs_xbar_after_5s", s.max_abs_error_after_5s_rad, "rad");
  PrintFigure("mean_abs_u_healthy", s.mean_abs_u_healthy_Nm, "Nm");
  PrintFigure("mean_abs_u_faulty", s.mean_abs_u_faulty_Nm, "Nm");
  const std::uint64_t rejected = task.counters().rejected_by_controller + unanswered;
  PrintFigure("rejected_steps", static_cast<double>(rejected), "1");
  PrintCost("control_step", step_cost);
  PrintCost("task_period", task_cost);
  return (rejected == 0 && s.saturated_fraction == 0.0) ? 0 : 1;
}
