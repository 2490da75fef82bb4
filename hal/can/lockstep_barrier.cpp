#include "hal/can/lockstep_barrier.hpp"

#include <algorithm>
#include <ctime>

namespace arkin::hal {

namespace {

std::int64_t wall_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

CanFrame make_lockstep_frame(std::uint32_t id, std::int64_t t_ns) noexcept {
  CanFrame f;
  f.id = id;
  f.flags = CanFrame::kExtended;
  f.len = 8;
  const auto t = static_cast<std::uint64_t>(t_ns);
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(t >> (8 * i));
  return f;
}

bool is_lockstep_frame(const CanFrame& frame, std::uint32_t id, std::int64_t& t_ns) noexcept {
  if (frame.id != id || !(frame.flags & CanFrame::kExtended) || frame.len != 8) return false;
  std::uint64_t t = 0;
  for (std::size_t i = 0; i < 8; ++i) t |= std::uint64_t{frame.data[i]} << (8 * i);
  t_ns = static_cast<std::int64_t>(t);
  return true;
}

// ---- The master's side.

void LockstepMasterPort::sync_counters() noexcept {
  counters_ = inner_.counters();
  counters_.sent -= barriers_sent_;
  counters_.received = delivered_;
}

Status LockstepMasterPort::send(const CanFrame& frame) noexcept {
  const Status s = inner_.send(frame);
  sync_counters();
  return s;
}

Status LockstepMasterPort::send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept {
  const Status s = inner_.send_batch(frames, count, sent);
  sync_counters();
  return s;
}

bool LockstepMasterPort::receive(CanFrame& out) noexcept {
  if (count_ == 0) return false;
  out = pending_[head_];
  head_ = (head_ + 1) % pending_.size();
  --count_;
  ++delivered_;
  sync_counters();
  return true;
}

bool LockstepMasterPort::send_barrier(std::int64_t t_ns, std::int64_t deadline) noexcept {
  const CanFrame barrier = make_lockstep_frame(kLockstepBarrierId, t_ns);
  // Bounded by the deadline: a full transmit queue drains within milliseconds.
  for (;;) {
    if (inner_.send(barrier)) {
      ++barriers_sent_;
      return true;
    }
    if (wall_ns() >= deadline) return false;
    const timespec pause{0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
}

bool LockstepMasterPort::await_echo(std::int64_t t_ns, std::int64_t deadline) noexcept {
  // Bounded by the deadline: every pass waits for the socket or finds a frame.
  for (;;) {
    CanFrame f;
    while (inner_.receive(f)) {
      std::int64_t echoed = 0;
      if (is_lockstep_frame(f, kLockstepEchoId, echoed)) {
        ++echoes_taken_;
        if (echoed == t_ns) return true;
        continue;  // the echo of an earlier probe or of a step that timed out: not this one
      }
      if (count_ == pending_.size()) {
        ++overflows_;
        continue;
      }
      f.timestamp_ns = 0;  // simulated time: the kernel's receive stamp is not part of the run
      pending_[(head_ + count_) % pending_.size()] = f;
      ++count_;
    }
    const std::int64_t left = deadline - wall_ns();
    if (left <= 0) return false;
    inner_.wait_readable(left < 10'000'000 ? left : 10'000'000);
  }
}

void LockstepMasterPort::step_peer(std::int64_t t_ns) noexcept {
  if (lost_) return;
  ++steps_;
  const std::int64_t deadline = wall_ns() + step_timeout_ns_;
  lost_ = !send_barrier(t_ns, deadline) || !await_echo(t_ns, deadline);
  sync_counters();
}

bool LockstepMasterPort::probe(std::int64_t timeout_ns) noexcept {
  if (lost_) return false;
  // A time of this port's own: another master's probe on the bus is not taken for this one's.
  const std::int64_t t = -1 - (wall_ns() & 0x3FFFFFFFFFFF);
  const std::int64_t deadline = wall_ns() + timeout_ns;
  // Bounded: one attempt per 100 ms until the deadline.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const std::int64_t resend = std::min(deadline, wall_ns() + 100'000'000);
    if (send_barrier(t, resend) && await_echo(t, resend)) {
      head_ = count_ = 0;  // what came before the echo (an earlier arm's heartbeats) is not part of this run
      sync_counters();
      return true;
    }
    if (wall_ns() >= deadline) break;
  }
  lost_ = true;
  sync_counters();
  return false;
}

// ---- The arm's side.

bool LockstepArmPort::next_barrier(std::int64_t& t_ns) noexcept {
  if (have_barrier_) {
    t_ns = barrier_t_;
    return true;
  }
  CanFrame f;
  // Frames after a barrier stay in the socket until that barrier is echoed.
  for (std::size_t budget = before_.size() + 1; budget > 0 && inner_.receive(f); --budget) {
    if (is_lockstep_frame(f, kLockstepBarrierId, barrier_t_)) {
      if (barrier_t_ < 0) head_ = count_ = 0;  // a probe: what came before it belongs to an earlier run
      have_barrier_ = true;
      t_ns = barrier_t_;
      return true;
    }
    if (count_ == before_.size()) {
      ++overflows_;
      continue;
    }
    before_[(head_ + count_) % before_.size()] = f;
    ++count_;
  }
  return false;
}

bool LockstepArmPort::receive(CanFrame& out) noexcept {
  if (count_ == 0) return false;
  out = before_[head_];
  head_ = (head_ + 1) % before_.size();
  --count_;
  return true;
}

Status LockstepArmPort::echo(std::int64_t t_ns) noexcept {
  have_barrier_ = false;
  return inner_.send(make_lockstep_frame(kLockstepEchoId, t_ns));
}

}  // namespace arkin::hal
