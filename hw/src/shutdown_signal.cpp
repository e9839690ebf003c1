#include "speedy/hw/shutdown_signal.hpp"

#include <signal.h>

#include <atomic>

namespace speedy::hw {

namespace {

std::atomic<int> requested_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void onShutdownSignal(int signal_number) {
  requested_signal.store(signal_number, std::memory_order_relaxed);
}

}  // namespace

void installShutdownHandlers() {
  struct sigaction action {};
  action.sa_handler = onShutdownSignal;
  sigemptyset(&action.sa_mask);
  // No SA_RESTART: a blocked read returns so the flag is seen at once. SA_RESETHAND: a second signal
  // gets the default action.
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool shutdownRequested() { return requested_signal.load(std::memory_order_relaxed) != 0; }

int shutdownSignal() { return requested_signal.load(std::memory_order_relaxed); }

void clearShutdownRequest() { requested_signal.store(0, std::memory_order_relaxed); }

}  // namespace speedy::hw
