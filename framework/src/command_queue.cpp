#include "mca/command_queue.h"

#include <stdexcept>

namespace mca {

// Bounded MPMC queue after D. Vyukov's design: each cell carries a sequence number that
// says whose turn it is (producer at pos, consumer at pos + 1).
CommandQueue::CommandQueue(size_t capacity) {
  if (capacity < 2 || (capacity & (capacity - 1)) != 0)
    throw std::invalid_argument("CommandQueue capacity must be a power of two >= 2");
  mask_ = capacity - 1;
  cells_.reset(new Cell[capacity]);
  for (size_t i = 0; i < capacity; ++i) cells_[i].seq.store(i, std::memory_order_relaxed);
}

bool CommandQueue::push(Command&& c) {
  size_t pos = head_.load(std::memory_order_relaxed);
  for (;;) {
    Cell& cell = cells_[pos & mask_];
    size_t seq = cell.seq.load(std::memory_order_acquire);
    intptr_t diff = intptr_t(seq) - intptr_t(pos);
    if (diff == 0) {
      if (head_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
        cell.cmd.kind = c.kind;
        cell.cmd.param = c.param;
        cell.cmd.value.d = c.value.d;
        cell.cmd.value.i = c.value.i;
        cell.cmd.value.b = c.value.b;
        cell.cmd.value.s = std::move(c.value.s);  // frees a displaced old value here, in the producer
        cell.cmd.vec = c.vec;
        cell.cmd.index = c.index;
        cell.cmd.number = c.number;
        cell.seq.store(pos + 1, std::memory_order_release);
        return true;
      }
    } else if (diff < 0) {
      return false;  // full
    } else {
      pos = head_.load(std::memory_order_relaxed);
    }
  }
}

size_t CommandQueue::drain() {
  size_t n = 0;
  for (;;) {
    size_t pos = tail_.load(std::memory_order_relaxed);
    Cell& cell = cells_[pos & mask_];
    size_t seq = cell.seq.load(std::memory_order_acquire);
    if (intptr_t(seq) - intptr_t(pos + 1) < 0) return n;  // empty
    tail_.store(pos + 1, std::memory_order_relaxed);    // single consumer: the loop
    Command& c = cell.cmd;
    if (c.kind == Command::kParam) {
      c.param->apply(c.value);  // swaps: the old value stays in the cell
    } else {
      c.vec->set(c.index, c.number);
      c.vec->mark_changed();
    }
    cell.seq.store(pos + mask_ + 1, std::memory_order_release);
    ++n;
  }
}

}  // namespace mca
