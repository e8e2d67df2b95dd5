#include "firmware/platform/linux/replay/replay.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <deque>

#include "common/bus/can_bus.hpp"

namespace hil::replay {
namespace {

using protocol::CanFrame;
using protocol::MessageId;

// The control task's bus in a replay: serves the frames handed to it in
// order, and keeps what the task sends.
class ReplayBus final : public bus::CanBus {
 public:
  void Push(const CanFrame& f) { inbox_.push_back(f); }
  std::vector<CanFrame>& sent() { return sent_; }

 private:
  bool DoReceive(CanFrame& f) override {
    if (next_ == inbox_.size()) {
      inbox_.clear();
      next_ = 0;
      return false;
    }
    f = inbox_[next_++];
    ++stats_.rx;
    return true;
  }
  bool DoSend(const CanFrame& f) override {
    sent_.push_back(f);
    ++stats_.tx;
    return true;
  }
  bool DoWaitReadable(int64_t /*timeout_ns*/) override { return next_ < inbox_.size(); }
  bus::BusStats DoStats() const override { return stats_; }

  std::vector<CanFrame> inbox_;
  std::size_t next_ = 0;
  std::vector<CanFrame> sent_;
  bus::BusStats stats_{};
};

enum class Role { kInput, kCommand, kSkip, kInvalid };

bool Is(const CanFrame& f, MessageId m) {
  return protocol::MessageIdOf(f.id) == static_cast<uint8_t>(m);
}

// What a frame of the record is to the node's firmware; `bad` says why an
// invalid one is.
Role Classify(const LoggedFrame& lf, uint8_t node, InvalidFrame& bad) {
  const CanFrame& f = lf.frame;
  if (protocol::NodeIdOf(f.id) != node) return Role::kSkip;
  protocol::DecodeStatus st = protocol::DecodeStatus::kOk;
  if (Is(f, MessageId::kState)) {
    protocol::StateRawMsg s{};
    st = protocol::Decode(f, s);
    bad.message = "State";
  } else if (Is(f, MessageId::kCommand)) {
    protocol::CommandRawMsg c{};
    st = protocol::Decode(f, c);
    bad.message = "Command";
  } else if (Is(f, MessageId::kRunControl)) {
    protocol::RunControlMsg rc{};
    st = protocol::Decode(f, rc);
    bad.message = "RunControl";
  } else {
    return Role::kSkip;
  }
  if (st != protocol::DecodeStatus::kOk) {
    bad.line = lf.line;
    bad.reason = protocol::ToString(st);
    return Role::kInvalid;
  }
  return Is(f, MessageId::kCommand) ? Role::kCommand : Role::kInput;
}

bool SameFrame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data.data(), b.data.data(), a.dlc) == 0;
}

}  // namespace

std::vector<bool> WakePoints(const CandumpLog& log, uint8_t node) {
  constexpr std::size_t kNone = ~std::size_t{0};
  std::vector<bool> wake(log.frames.size(), false);
  std::vector<std::size_t> states;  // the State frames of the current inputs
  std::size_t last_input = kNone;
  std::size_t commands = 0;  // recorded Commands after them
  auto close = [&] {
    if (last_input == kNone) return;
    // k Commands after n States: the last k States each ended a wake-up
    // (the first of them with every frame before it).
    const std::size_t k = std::min(commands, states.size());
    for (std::size_t i = states.size() - k; i < states.size(); ++i) wake[states[i]] = true;
    wake[last_input] = true;
    states.clear();
    last_input = kNone;
    commands = 0;
  };
  for (std::size_t i = 0; i < log.frames.size(); ++i) {
    InvalidFrame bad;
    const Role role = Classify(log.frames[i], node, bad);
    if (role == Role::kCommand) {
      ++commands;
    } else if (role == Role::kInput) {
      if (commands > 0) close();
      last_input = i;
      if (Is(log.frames[i].frame, MessageId::kState)) states.push_back(i);
    }
  }
  close();
  return wake;
}

void CompareCommand(ReplayReport& r, const LoggedFrame* recorded, const CanFrame* replayed,
                    uint32_t period) {
  ++r.commands_replayed;
  if (recorded != nullptr && replayed != nullptr && SameFrame(recorded->frame, *replayed)) {
    ++r.identical;
    return;
  }
  ++r.differences;
  if (r.first_difference) return;
  CommandDifference d;
  d.index = r.commands_replayed - 1;
  d.period = period;
  d.recorded = recorded != nullptr;
  d.replayed = replayed != nullptr;
  if (recorded != nullptr) {
    d.line = recorded->line;
    d.record_ns = recorded->time_ns - r.start_ns;
    d.recorded_frame = recorded->frame;
  }
  if (replayed != nullptr) d.replayed_frame = *replayed;
  r.first_difference = d;
}

Batches LockstepBatches(const CandumpLog& log, uint8_t node) {
  Batches b;
  const std::vector<bool> wake = WakePoints(log, node);
  for (std::size_t i = 0; i < log.frames.size(); ++i) {
    const LoggedFrame& lf = log.frames[i];
    InvalidFrame bad;
    switch (Classify(lf, node, bad)) {
      case Role::kSkip:
      case Role::kInvalid:
        break;
      case Role::kInput:
        b.text += FrameText(lf.frame) + (wake[i] ? "\n.\n" : "\n");
        break;
      case Role::kCommand:
        b.recorded.push_back(&lf);
        break;
    }
  }
  return b;
}

ReplayReport CompareAnswers(const Batches& batches, const std::vector<Answer>& answers,
                            int64_t start_ns) {
  ReplayReport r;
  r.start_ns = start_ns;
  std::size_t next = 0;  // the next answer with a Command
  auto replayed = [&]() -> const Answer* {
    while (next < answers.size() && !answers[next].command) ++next;
    return next < answers.size() ? &answers[next++] : nullptr;
  };
  uint32_t last_step = 0;
  for (const LoggedFrame* recorded : batches.recorded) {
    const Answer* a = replayed();
    if (a != nullptr) last_step = a->step;
    CompareCommand(r, recorded, a != nullptr ? &a->frame : nullptr, last_step);
  }
  for (const Answer* a = replayed(); a != nullptr; a = replayed()) {
    CompareCommand(r, nullptr, &a->frame, a->step);
  }
  return r;
}

namespace {

template <typename S>
class Replayer {
 public:
  Replayer(const CandumpLog& log, const ReplaySetup& setup)
      : log_(log), node_(setup.task.node_id), task_(setup.task, bus_) {}

  ReplayReport Run() {
    const std::vector<bool> wake = WakePoints(log_, node_);
    for (std::size_t i = 0; i < log_.frames.size(); ++i) {
      const LoggedFrame& lf = log_.frames[i];
      InvalidFrame bad;
      const Role role = Classify(lf, node_, bad);
      if (r_.stopped && role != Role::kCommand) {
        if (protocol::NodeIdOf(lf.frame.id) == node_) ++r_.after_stop;
        continue;
      }
      switch (role) {
        case Role::kSkip:
          ++r_.skipped;
          break;
        case Role::kInvalid:
          AddInvalid(bad);
          break;
        case Role::kInput:
          Feed(lf);
          if (wake[i]) Wake();
          break;
        case Role::kCommand:
          ++r_.commands_recorded;
          NoteCounter(lf);
          Match(&lf);
          break;
      }
    }
    while (!replayed_.empty()) Match(nullptr);
    r_.task = task_.counters();
    return r_;
  }

 private:
  void AddInvalid(const InvalidFrame& bad) {
    if (r_.invalid.size() < kMaxListed) r_.invalid.push_back(bad);
    ++r_.invalid_count;
  }

  // In lockstep each new Command counts on by one and a re-send repeats it.
  void NoteCounter(const LoggedFrame& lf) {
    const uint8_t counter = protocol::E2eCounterOf(lf.frame);
    if (have_counter_ && counter != last_counter_ &&
        counter != protocol::NextCounter(last_counter_)) {
      if (r_.command_gaps++ == 0) {
        r_.gap_line = lf.line;
        r_.gap_from = last_counter_;
        r_.gap_to = counter;
      }
    }
    have_counter_ = true;
    last_counter_ = counter;
  }

  void Feed(const LoggedFrame& lf) {
    if (Is(lf.frame, MessageId::kState)) ++r_.states;
    if (Is(lf.frame, MessageId::kRunControl)) {
      protocol::RunControlMsg rc{};
      (void)protocol::Decode(lf.frame, rc);  // valid: Classify decoded it
      if (rc.command != protocol::RunCommand::kStop && !r_.start_seen) {
        r_.start_seen = true;
        r_.first_start = rc;
        first_start_ = &lf;
      }
    }
    bus_.Push(lf.frame);
  }

  // One wake of hil-firmware's lockstep loop on the frames received since
  // the last one (WakePoints); what the task sends is queued.
  void Wake() {
    bus_.sent().clear();
    task_.Poll();
    if (task_.started() && !r_.started) NoteStart();
    if (task_.e2e_fault()) {
      r_.e2e_fault = true;
      r_.stopped = true;
    } else if (task_.started()) {
      (void)task_.ServiceLockstep();
    }
    if (task_.stop_requested()) r_.stopped = true;
    for (const CanFrame& f : bus_.sent()) {
      if (Is(f, MessageId::kCommand)) replayed_.push_back({true, f, task_.step()});
    }
  }

  // The recorded Commands and the replayed ones, each in order (`recorded`
  // null: the replay sent one more than the record holds).
  void Match(const LoggedFrame* recorded) {
    if (replayed_.empty()) {
      CompareCommand(r_, recorded, nullptr, task_.step());
      return;
    }
    const Answer a = replayed_.front();
    replayed_.pop_front();
    CompareCommand(r_, recorded, &a.frame, a.step);
  }

  void NoteStart() {
    r_.started = true;
    r_.start.command = task_.start_command();
    r_.start.period_ns = task_.announced_period_ns();
    r_.start.run_nonce = task_.run_nonce();
    if (first_start_ != nullptr) {  // the task takes the first start it expects
      r_.start_line = first_start_->line;
      r_.start_ns = first_start_->time_ns;
    }
  }

  const CandumpLog& log_;
  uint8_t node_;
  ReplayBus bus_;
  app::ControlTask<S> task_;
  ReplayReport r_{};
  const LoggedFrame* first_start_ = nullptr;  // the record's first RunControl start
  std::deque<Answer> replayed_;               // Commands sent, not yet matched
  bool have_counter_ = false;                 // a recorded Command was seen
  uint8_t last_counter_ = 0;                  // its E2E counter
};

}  // namespace

template <typename S>
ReplayReport Replay(const CandumpLog& log, const ReplaySetup& setup) {
  Replayer<S> replayer(log, setup);
  return replayer.Run();
}

template ReplayReport Replay<double>(const CandumpLog&, const ReplaySetup&);
template ReplayReport Replay<float>(const CandumpLog&, const ReplaySetup&);
template ReplayReport Replay<fixed::ControlFixed>(const CandumpLog&, const ReplaySetup&);

std::string DescribeCommand(const CanFrame& frame) {
  protocol::CommandMsg c{};
  const protocol::DecodeStatus st = protocol::Decode(frame, c);
  if (st != protocol::DecodeStatus::kOk) return std::string("not a Command: ") + ToString(st);
  protocol::CommandRawMsg raw{};
  (void)protocol::Decode(frame, raw);
  char text[160];
  std::snprintf(text, sizeof text,
                "u = %.6f N*m (raw %" PRId32 "), counter %u, echo %u, flags 0x%02X, digest 0x%02X",
                c.u_Nm, raw.u_raw, static_cast<unsigned>(c.counter),
                static_cast<unsigned>(c.echo_counter), static_cast<unsigned>(c.flags),
                static_cast<unsigned>(raw.state_digest));
  return text;
}

}  // namespace hil::replay
